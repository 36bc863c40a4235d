// lhmp view: the page's own code (docs/viz.md, "Interactive view"). Reads the data block written
// by lhmp view, draws the layers with Leaflet (CRS.Simple: lat = y, lng = x, in metres) and its own
// canvas layers, and keeps the state in the URL fragment: #t=17:00&layer=flow,walls&traj=P.I&
// zoom=3&c=X,Y.
(function () {
  'use strict';
  var errBox = document.getElementById('lhmp-errors');
  var stateEl = document.getElementById('lhmp-state');
  (window.__lhmpEarlyErrors || []).forEach(function (e) {
    errBox.textContent += e + '\n';
    errBox.hidden = false;
  });
  window.addEventListener('unhandledrejection', function (e) {
    window.onerror('unhandled rejection: ' + e.reason, '', 0, 0);
  });

  var D = JSON.parse(document.getElementById('lhmp-data').textContent);
  var LAYERS = ['flow', 'coverage', 'nll', 'walls', 'plans', 'predictions'];
  var COMP = 3, CB = 15;

  function bytes(s) {
    var bin = atob(s), u = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; ++i) u[i] = bin.charCodeAt(i);
    return u;
  }
  var G = D.grid, N = D.ncells, F = D.frames.length;
  var cellB = bytes(D.cells), cellIdx = new Uint32Array(N);
  for (var i = 0; i < N; ++i)
    cellIdx[i] = (cellB[4 * i] | (cellB[4 * i + 1] << 8) | (cellB[4 * i + 2] << 16) |
                  (cellB[4 * i + 3] << 24)) >>> 0;
  var mix = bytes(D.mix);
  var cov = D.cov ? bytes(D.cov) : null;
  var lookup = new Int32Array(G.nx * G.ny).fill(-1);
  for (i = 0; i < N; ++i) lookup[cellIdx[i]] = i;
  var nllAt = null;
  if (D.nll) {
    nllAt = new Map();
    D.nll.cells.forEach(function (c, k) { nllAt.set(c, k); });
  }
  var trajById = new Map();
  (D.trajectories || []).forEach(function (t) { trajById.set(t.id, t); });

  // ---- state and fragment -------------------------------------------------------------------
  var defaults = ['flow', 'walls', 'plans', 'predictions'];
  var state = { frame: 0, layers: new Set(defaults), traj: '', zoom: null, c: null, probe: null };
  var available = {
    flow: true, coverage: !!cov, nll: !!D.nll, walls: !!D.walls,
    plans: D.plans.length > 0, predictions: (D.trajectories || []).length > 0
  };
  var notes = [];

  function clockMinutes(label) {
    var m = /(\d{1,2}):(\d{2})$/.exec(label || '');
    return m ? Number(m[1]) * 60 + Number(m[2]) : null;
  }
  function frameOfTime(text) {
    for (var f = 0; f < F; ++f) if (D.frames[f].label === text) return f;
    var want = clockMinutes(text);
    if (want === null) return null;
    var best = null, bd = Infinity;
    for (f = 0; f < F; ++f) {
      var m = clockMinutes(D.frames[f].label);
      if (m === null) continue;
      var d = Math.abs(m - want);
      d = Math.min(d, 1440 - d);
      if (d < bd) { bd = d; best = f; }
    }
    return best;
  }
  function parseFragment() {
    var out = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      if (!kv) return;
      var k = kv.indexOf('=');
      var key = decodeURIComponent(k < 0 ? kv : kv.slice(0, k));
      out[key] = k < 0 ? '' : decodeURIComponent(kv.slice(k + 1));
    });
    return out;
  }
  function applyFragment() {
    var p = parseFragment();
    var msgs = [];
    if ('t' in p) {
      var f = F > 1 ? frameOfTime(p.t) : 0;
      if (f === null) msgs.push('t=' + p.t + ': not a time of this map (HH:MM)');
      else {
        state.frame = f;
        if (F > 1 && D.frames[f].label !== p.t)
          msgs.push('t=' + p.t + ': shown at the nearest frame, ' + D.frames[f].label);
      }
    }
    if ('layer' in p) {
      state.layers = new Set();
      p.layer.split(',').forEach(function (l) {
        if (!l) return;
        if (LAYERS.indexOf(l) < 0) msgs.push('layer=' + l + ': unknown (' + LAYERS.join(', ') + ')');
        else state.layers.add(l);
      });
    }
    if ('traj' in p) {
      if (p.traj && !trajById.has(p.traj)) msgs.push('traj=' + p.traj + ': no such trajectory');
      else state.traj = p.traj;
    }
    state.zoom = 'zoom' in p && isFinite(Number(p.zoom)) ? Number(p.zoom) : null;
    state.c = null;
    if ('c' in p) {
      var xy = p.c.split(',').map(Number);
      if (xy.length === 2 && isFinite(xy[0]) && isFinite(xy[1])) state.c = xy;
    }
    state.probe = null;
    if ('probe' in p) {
      var pr = p.probe.split(',').map(Number);
      if (pr.length === 2 && isFinite(pr[0]) && isFinite(pr[1])) state.probe = pr;
      else msgs.push('probe=' + p.probe + ': x,y in metres expected');
    }
    document.getElementById('time-note').textContent = msgs.join('; ');
  }
  var lastHash = null, writing = true;
  function fragmentText() {
    var parts = [];
    if (F > 1) parts.push('t=' + D.frames[state.frame].label);
    parts.push('layer=' + LAYERS.filter(function (l) { return state.layers.has(l); }).join(','));
    if (state.traj) parts.push('traj=' + state.traj);
    if (state.probe) parts.push('probe=' + state.probe[0] + ',' + state.probe[1]);
    if (map) {
      var c = map.getCenter();
      parts.push('zoom=' + (Math.round(map.getZoom() * 100) / 100));
      parts.push('c=' + (Math.round(c.lng * 10) / 10) + ',' + (Math.round(c.lat * 10) / 10));
    }
    return parts.join('&').replace(/ /g, '%20');
  }
  function writeFragment() {
    if (writing) return;
    var h = fragmentText();
    if (h === lastHash) return;
    lastHash = h;
    try {
      history.replaceState(null, '', '#' + h);
    } catch (e) {
      location.hash = h;
    }
  }
  function publishState() {
    stateEl.setAttribute('data-frame', String(state.frame));
    stateEl.setAttribute('data-time', D.frames[state.frame].label);
    stateEl.setAttribute('data-layers',
      LAYERS.filter(function (l) { return state.layers.has(l); }).join(','));
    stateEl.setAttribute('data-traj', state.traj);
    if (map) stateEl.setAttribute('data-zoom', String(map.getZoom()));
  }

  // ---- colours ------------------------------------------------------------------------------
  var VIRIDIS = [[68, 1, 84], [71, 45, 123], [59, 82, 139], [44, 114, 142], [33, 145, 140],
    [40, 174, 128], [94, 201, 98], [173, 220, 48], [253, 231, 37]];
  function viridis(v) {
    v = Math.max(0, Math.min(1, v)) * (VIRIDIS.length - 1);
    var k = Math.min(VIRIDIS.length - 2, Math.floor(v)), f = v - k, a = VIRIDIS[k], b = VIRIDIS[k + 1];
    return 'rgb(' + Math.round(a[0] + f * (b[0] - a[0])) + ',' + Math.round(a[1] + f * (b[1] - a[1])) +
      ',' + Math.round(a[2] + f * (b[2] - a[2])) + ')';
  }
  function headingColour(theta, light) {  // hue θ/2π, as lhmp render's headingColor
    var deg = ((theta * 180 / Math.PI) % 360 + 360) % 360;
    return 'hsl(' + deg.toFixed(1) + ',100%,' + (light || 45) + '%)';
  }

  // ---- the map ------------------------------------------------------------------------------
  var W = D.world;
  var worldBounds = L.latLngBounds([W[2], W[0]], [W[3], W[1]]);
  // The first view: the exported cells (where the map answers), not the whole occupancy extent.
  var cellBounds = null;
  (function () {
    var x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (var k = 0; k < N; ++k) {
      var ix = cellIdx[k] % G.nx, iy = (cellIdx[k] - ix) / G.nx;
      x0 = Math.min(x0, ix), x1 = Math.max(x1, ix), y0 = Math.min(y0, iy), y1 = Math.max(y1, iy);
    }
    cellBounds = N ? L.latLngBounds([G.y0 + y0 * G.step, G.x0 + x0 * G.step],
      [G.y0 + (y1 + 1) * G.step, G.x0 + (x1 + 1) * G.step]) : worldBounds;
  })();
  var map = null;
  map = L.map('map', {
    crs: L.CRS.Simple, zoomSnap: 0.25, zoomDelta: 0.5, wheelPxPerZoomLevel: 90,
    attributionControl: false, zoomAnimation: false, fadeAnimation: false, minZoom: -4, maxZoom: 8
  });
  [['lhmp-heat', 350], ['lhmp-walls', 380], ['lhmp-flow', 390]].forEach(function (p) {
    var pane = map.createPane(p[0]);
    pane.style.zIndex = p[1];
    pane.style.pointerEvents = 'none';
    pane.classList.add(p[0]);
  });
  L.control.scale({ imperial: false, metric: true }).addTo(map);

  var CanvasLayer = L.Layer.extend({
    initialize: function (pane, draw, opacity) { this._pane = pane; this._draw = draw; this._opacity = opacity || 1; },
    onAdd: function (m) {
      this._c = L.DomUtil.create('canvas', 'lhmp-canvas');
      this._c.style.opacity = String(this._opacity);  // heat layers: opaque cells, see-through layer
      m.getPane(this._pane).appendChild(this._c);
      m.on('moveend zoomend resize viewreset', this._reset, this);
      this._reset();
    },
    onRemove: function (m) {
      L.DomUtil.remove(this._c);
      m.off('moveend zoomend resize viewreset', this._reset, this);
    },
    redraw: function () { if (this._map) this._reset(); },
    _reset: function () {
      var m = this._map, size = m.getSize(), r = window.devicePixelRatio || 1;
      L.DomUtil.setPosition(this._c, m.containerPointToLayerPoint([0, 0]));
      this._c.width = Math.round(size.x * r);
      this._c.height = Math.round(size.y * r);
      this._c.style.width = size.x + 'px';
      this._c.style.height = size.y + 'px';
      var ctx = this._c.getContext('2d');
      ctx.setTransform(r, 0, 0, r, 0, 0);
      ctx.clearRect(0, 0, size.x, size.y);
      this._draw(ctx, m, size);
    }
  });

  function projector(m) {
    var s = Math.pow(2, m.getZoom()), o = m.latLngToContainerPoint([0, 0]);
    return { s: s, x: function (x) { return o.x + x * s; }, y: function (y) { return o.y - y * s; } };
  }
  function cellXY(c) {
    var ix = c % G.nx, iy = (c - ix) / G.nx;
    return [G.x0 + (ix + 0.5) * G.step, G.y0 + (iy + 0.5) * G.step, ix, iy];
  }
  function comp(frame, cell, k) {
    var o = (frame * N + cell) * CB + k * 5;
    if (mix[o] === 0) return null;
    return {
      w: mix[o] / 255, speed: mix[o + 1] * 0.02, heading: mix[o + 2] * 2 * Math.PI / 256,
      sdSpeed: mix[o + 3] * 0.01, sdHeading: mix[o + 4] * Math.PI / 255
    };
  }

  function arrow(ctx, px, py, theta, len, colour, width, alpha) {
    var dx = Math.cos(theta), dy = -Math.sin(theta);
    var x0 = px - 0.5 * len * dx, y0 = py - 0.5 * len * dy, x1 = px + 0.5 * len * dx, y1 = py + 0.5 * len * dy;
    var head = Math.max(3, 0.35 * len);
    ctx.globalAlpha = alpha;
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1, y1);
    ctx.moveTo(x1 - head * Math.cos(theta - 0.45), y1 + head * Math.sin(theta - 0.45));
    ctx.lineTo(x1, y1);
    ctx.lineTo(x1 - head * Math.cos(theta + 0.45), y1 + head * Math.sin(theta + 0.45));
    ctx.stroke();
  }

  var flowLayer = new CanvasLayer('lhmp-flow', function (ctx, m, size) {
    var p = projector(m), cellPx = G.step * p.s;
    var stride = Math.max(1, Math.ceil(11 / cellPx)), spacing = cellPx * stride, drawn = 0;
    ctx.lineCap = 'round';
    ctx.lineJoin = 'round';
    for (var i = 0; i < N; ++i) {
      var xy = cellXY(cellIdx[i]);
      if (stride > 1 && (xy[2] % stride || xy[3] % stride)) continue;
      var px = p.x(xy[0]), py = p.y(xy[1]);
      if (px < -spacing || py < -spacing || px > size.x + spacing || py > size.y + spacing) continue;
      var c0 = comp(state.frame, i, 0);
      if (!c0) continue;
      for (var k = COMP - 1; k >= 1; --k) {  // the others, faint, under the dominant one
        var c = comp(state.frame, i, k);
        if (!c || c.w < 0.05) continue;
        var l = D.heading_only ? 0.6 * spacing : Math.max(0.25, Math.min(1.1, c.speed / 1.4)) * 0.85 * spacing;
        arrow(ctx, px, py, c.heading, l, headingColour(c.heading, 55), 1, 0.25 + 0.35 * c.w);
      }
      var len = D.heading_only ? 0.8 * spacing : Math.max(0.3, Math.min(1.15, c0.speed / 1.4)) * 0.9 * spacing;
      arrow(ctx, px, py, c0.heading, len, headingColour(c0.heading), spacing > 14 ? 2.2 : 1.6, 1);
      ++drawn;
    }
    ctx.globalAlpha = 1;
    stateEl.setAttribute('data-arrows', String(drawn));
  });

  function fillCell(ctx, p, x, y, colour) {
    var h = 0.5 * G.step * p.s;
    ctx.fillStyle = colour;
    ctx.fillRect(p.x(x) - h, p.y(y) - h, 2 * h + 0.6, 2 * h + 0.6);
  }
  var coverageLayer = new CanvasLayer('lhmp-heat', function (ctx, m) {
    if (!cov) return;
    var p = projector(m);
    for (var i = 0; i < N; ++i) {
      var v = cov[state.frame * N + i];
      if (v === 255) continue;
      var xy = cellXY(cellIdx[i]);
      fillCell(ctx, p, xy[0], xy[1], viridis(v / 250));
    }
  }, 0.7);
  var nllLayer = new CanvasLayer('lhmp-heat', function (ctx, m) {
    if (!D.nll) return;
    var p = projector(m), lo = D.nll.lo, hi = D.nll.hi;
    D.nll.cells.forEach(function (c, k) {
      var xy = cellXY(c);
      fillCell(ctx, p, xy[0], xy[1], viridis((D.nll.mean[k] - lo) / (hi - lo)));
    });
  }, 0.8);
  var wallsLayer = D.walls
    ? L.imageOverlay(D.walls.png, worldBounds, { pane: 'lhmp-walls', interactive: false })
    : null;

  // ---- plans --------------------------------------------------------------------------------
  var plansLayer = L.layerGroup();
  var AGAINST = { '1': '#d62728', '0': '#1f77b4', '-': '#999999' };
  function fmt(v, d) { return typeof v === 'number' ? v.toFixed(d) : String(v); }
  function drawPlans() {
    plansLayer.clearLayers();
    var info = [];
    D.plans.forEach(function (pl) {
      var flags = pl.against[state.frame] || '', runStart = 0, len = 0, against = 0;
      for (var i = 0; i <= flags.length; ++i) {
        if (i < flags.length) {
          var dx = pl.path[i + 1][0] - pl.path[i][0], dy = pl.path[i + 1][1] - pl.path[i][1];
          var l = Math.sqrt(dx * dx + dy * dy);
          len += l;
          if (flags[i] === '1') against += l;
        }
        if (i === flags.length || (i > runStart && flags[i] !== flags[runStart])) {
          if (i > runStart) {
            var pts = pl.path.slice(runStart, i + 1).map(function (q) { return [q[1], q[0]]; });
            L.polyline(pts, { color: AGAINST[flags[runStart]], weight: 4, opacity: 0.95 })
              .bindTooltip(pl.name).addTo(plansLayer);
          }
          runStart = i;
        }
      }
      var a = pl.path[0], b = pl.path[pl.path.length - 1];
      L.circleMarker([a[1], a[0]], { radius: 5, color: '#000', fillColor: '#fff', fillOpacity: 1, weight: 2 })
        .bindTooltip(pl.name + ': start').addTo(plansLayer);
      L.circleMarker([b[1], b[0]], { radius: 5, color: '#000', fillColor: '#000', fillOpacity: 1, weight: 2 })
        .bindTooltip(pl.name + ': goal').addTo(plansLayer);
      var s = pl.summary, line = '<b>' + pl.name + '</b>: ' + fmt(len, 1) + ' m drawn, ' +
        fmt(len > 0 ? 100 * against / len : 0, 0) + ' % against the flow shown';
      if (s) {
        line += '<br>planner: ' + (s.solved ? 'solved' : 'not solved') + ', length ' + fmt(s.length_m, 1) +
          ' m, MoD cost ' + fmt(s.mod_cost, 2) + ', against flow ' + fmt(100 * s.against_flow_fraction, 0) +
          ' % (at its planning time)';
      } else line += '<br>(no plan JSON beside the path)';
      info.push(line);
    });
    document.getElementById('plans-info').innerHTML = info.length
      ? '<span class="label">Plans</span> <span class="small"><span class="swatch" style="background:#d62728"></span>against ' +
        '<span class="swatch" style="background:#1f77b4"></span>along <span class="swatch" style="background:#999"></span>no information</span><div class="small">' +
        info.join('<br>') + '</div>'
      : '';
  }

  // ---- predictions --------------------------------------------------------------------------
  var predLayer = L.layerGroup();
  function drawPrediction() {
    predLayer.clearLayers();
    var info = document.getElementById('traj-info');
    var t = trajById.get(state.traj);
    if (!t) { info.textContent = (D.trajectories || []).length ? 'Choose a trajectory to see its fan.' : 'No predictions given (--predictions).'; return; }
    var xy = bytes(t.xy), off = 0, ml = null;
    for (var r = 0; r < t.len.length; ++r) {
      var pts = [[t.o[1], t.o[0]]];
      for (var k = 0; k < t.len[r]; ++k, off += 4) {
        var qx = (xy[off] | (xy[off + 1] << 8)) << 16 >> 16, qy = (xy[off + 2] | (xy[off + 3] << 8)) << 16 >> 16;
        pts.push([t.o[1] + qy * 0.02, t.o[0] + qx * 0.02]);
      }
      if (r === t.ml) ml = pts;
      else L.polyline(pts, { color: '#7b3294', weight: 1.2, opacity: 0.4, interactive: false }).addTo(predLayer);
    }
    if (ml) L.polyline(ml, { color: '#e6550d', weight: 2.5, opacity: 0.95 }).bindTooltip('most likely rollout').addTo(predLayer);
    var sw = function (p) { return [p[1], p[0]]; };
    if (t.truth.length) L.polyline(t.truth.map(sw), { color: '#2ca02c', weight: 3.5 }).bindTooltip('truth').addTo(predLayer);
    if (t.obs.length) L.polyline(t.obs.map(sw), { color: '#000', weight: 3.5 }).bindTooltip('observed').addTo(predLayer);
    L.circleMarker([t.o[1], t.o[0]], { radius: 4, color: '#000', fillColor: '#000', fillOpacity: 1 }).addTo(predLayer);
    info.innerHTML = 'person ' + t.person + ', start ' + t.clock + ', ' + t.len.length + (t.len.length === 1 ? ' rollout' : ' rollouts') + ' over ' +
      t.horizon_s + ' s<br><span class="swatch" style="background:#000"></span>observed (10 s) ' +
      '<span class="swatch" style="background:#2ca02c"></span>truth <span class="swatch" style="background:#7b3294"></span>rollouts' +
      (ml ? ' <span class="swatch" style="background:#e6550d"></span>most likely' : '');
  }
  var sel = document.getElementById('traj');
  sel.add(new Option((D.trajectories || []).length ? '(none)' : '(no predictions)', ''));
  (D.trajectories || []).forEach(function (t) {
    sel.add(new Option('person ' + t.person + ' · #' + t.index + ' · ' + t.clock, t.id));
  });

  // ---- hover readout ------------------------------------------------------------------------
  function nearestCell(x, y) {
    var ix = Math.floor((x - G.x0) / G.step), iy = Math.floor((y - G.y0) / G.step), best = -1, bd = Infinity;
    for (var r = 0; r <= 3 && best < 0; ++r)
      for (var jy = iy - r; jy <= iy + r; ++jy)
        for (var jx = ix - r; jx <= ix + r; ++jx) {
          if (jx < 0 || jy < 0 || jx >= G.nx || jy >= G.ny) continue;
          var k = lookup[jy * G.nx + jx];
          if (k < 0) continue;
          var cx = G.x0 + (jx + 0.5) * G.step - x, cy = G.y0 + (jy + 0.5) * G.step - y, d = cx * cx + cy * cy;
          if (d < bd) { bd = d; best = k; }
        }
    return best;
  }
  function readout(x, y) {
    var el = document.getElementById('readout');
    var k = nearestCell(x, y);
    var head = 'x ' + x.toFixed(1) + ', y ' + y.toFixed(1) + ' m';
    if (k < 0) { el.innerHTML = head + '<br>no exported cell within ' + (3 * G.step) + ' m'; return; }
    var xy = cellXY(cellIdx[k]);
    var h = head + ' → cell (' + xy[0].toFixed(2) + ', ' + xy[1].toFixed(2) + ') at ' + D.frames[state.frame].label +
      '<table><tr><th>#</th><th>weight</th><th>speed m/s</th><th>heading</th></tr>';
    var any = false;
    for (var j = 0; j < COMP; ++j) {
      var c = comp(state.frame, k, j);
      if (!c) continue;
      any = true;
      h += '<tr><td><span class="swatch" style="background:' + headingColour(c.heading) + '"></span>' + (j + 1) +
        '</td><td>' + c.w.toFixed(2) + '</td><td>' + (D.heading_only ? '–' : c.speed.toFixed(2) + ' ±' + c.sdSpeed.toFixed(2)) +
        '</td><td>' + (c.heading * 180 / Math.PI).toFixed(0) + '° ±' + (c.sdHeading * 180 / Math.PI).toFixed(0) + '°</td></tr>';
    }
    h += '</table>';
    if (!any) h += 'the map has no information here at this time';
    if (cov) {
      var v = cov[state.frame * N + k];
      h += '<br>coverage / intensity: ' + (v === 255 ? '–' : (v / 250).toFixed(2));
    }
    if (nllAt) {
      var q = nllAt.get(cellIdx[k]);
      h += '<br>NLL: ' + (q === undefined ? 'no test sample here' : D.nll.mean[q].toFixed(2) + ' (n = ' + D.nll.n[q] + ')');
    }
    el.innerHTML = h;
  }
  // Hover: the readout follows the mouse; a click pins it (probe=x,y in the fragment), so a link
  // reproduces it.
  var probeMarker = null;
  function showProbe() {
    if (probeMarker) { map.removeLayer(probeMarker); probeMarker = null; }
    if (!state.probe) return;
    readout(state.probe[0], state.probe[1]);
    probeMarker = L.circleMarker([state.probe[1], state.probe[0]], { radius: 6, color: '#000', weight: 2, fill: false, interactive: false }).addTo(map);
  }
  map.on('mousemove', function (e) { readout(e.latlng.lng, e.latlng.lat); });
  map.on('mouseout', function () { if (state.probe) readout(state.probe[0], state.probe[1]); });
  map.on('click', function (e) {
    state.probe = [Math.round(e.latlng.lng * 100) / 100, Math.round(e.latlng.lat * 100) / 100];
    render();
  });

  // ---- legend -------------------------------------------------------------------------------
  (function wheel() {
    var c = document.getElementById('wheel'), ctx = c.getContext('2d'), cx = 46, cy = 44;
    for (var a = 0; a < 360; a += 3) {
      var t0 = a * Math.PI / 180, t1 = (a + 4) * Math.PI / 180;
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.arc(cx, cy, 28, -t1, -t0);  // canvas angles run clockwise; headings counter-clockwise
      ctx.fillStyle = headingColour(t0);
      ctx.fill();
    }
    ctx.beginPath();
    ctx.arc(cx, cy, 15, 0, 2 * Math.PI);
    ctx.fillStyle = '#f6f6f4';
    ctx.fill();
    ctx.fillStyle = '#222';
    ctx.font = '10px sans-serif';
    ctx.textAlign = 'left';
    ctx.fillText('0°', cx + 31, cy + 4);
    ctx.textAlign = 'center';
    ctx.fillText('90°', cx, cy - 32);
    ctx.fillText('heading (+x = 0°)', cx, cy + 42);
  })();
  function heatLegend() {
    var el = document.getElementById('heat-legend'), parts = [];
    function bar(title, lo, hi) {
      var g = [];
      for (var k = 0; k <= 8; ++k) g.push(viridis(k / 8));
      return '<div class="small"><b>' + title + '</b><div style="width:150px;height:10px;background:linear-gradient(to right,' +
        g.join(',') + ')"></div><span>' + lo + '</span><span style="float:right">' + hi + '</span></div>';
    }
    if (state.layers.has('coverage') && cov) parts.push(bar('coverage / intensity', '0', '1'));
    if (state.layers.has('nll') && D.nll) parts.push(bar('mean NLL per cell', D.nll.lo.toFixed(1), D.nll.hi.toFixed(1)));
    el.innerHTML = parts.join('');
  }

  // ---- wiring -------------------------------------------------------------------------------
  var layerObj = { flow: flowLayer, coverage: coverageLayer, nll: nllLayer, walls: wallsLayer, plans: plansLayer, predictions: predLayer };
  var slider = document.getElementById('time');
  slider.max = String(F - 1);
  slider.disabled = F <= 1;
  document.getElementById('time-zone').textContent = F > 1
    ? (D.periodic ? 'local clock, UTC' + (D.utc_offset_h >= 0 ? '+' : '') + D.utc_offset_h : 'UTC' + (D.utc_offset_h >= 0 ? '+' : '') + D.utc_offset_h)
    : 'static map: one frame';
  document.getElementById('title').textContent = D.title;
  document.title = D.title;
  document.getElementById('map-info').textContent = D.map_type + ' map · ' + N + ' cells of ' + G.step + ' m · ' + F +
    ' frame' + (F > 1 ? 's' : '') + (D.heading_only ? ' · heading-only (bins of 45°)' : '');
  if (D.trajectory_note) notes.push(D.trajectory_note);
  if (D.nll) notes.push('NLL layer: ' + D.nll.samples + ' samples of ' + D.nll.source + ' (all times), mean ' + D.nll.nll_mean +
    ', colour scale 5–95th percentile of the cell means');
  document.getElementById('notes').innerHTML = notes.join('<br>');
  document.querySelectorAll('#layers input').forEach(function (box) {
    var l = box.getAttribute('data-layer');
    if (!available[l]) { box.disabled = true; box.parentNode.title = 'not in this page'; }
    box.addEventListener('change', function () {
      if (box.checked) state.layers.add(l); else state.layers.delete(l);
      render();
    });
  });
  slider.addEventListener('input', function () { state.frame = Number(slider.value); render(); });
  sel.addEventListener('change', function () {
    state.traj = sel.value;
    var t = trajById.get(state.traj);
    if (t) {
      if (F > 1 && typeof t.frame === 'number') state.frame = t.frame;
      state.layers.add('predictions');
      var b = L.latLngBounds([[t.o[1], t.o[0]]]);
      t.truth.forEach(function (p) { b.extend([p[1], p[0]]); });
      map.fitBounds(b.pad(0.6), { maxZoom: Math.max(map.getZoom(), 3) });
    }
    render();
  });

  var lastFrameDrawn = -1;
  function render() {
    slider.value = String(state.frame);
    var fr = D.frames[state.frame];
    document.getElementById('time-label').textContent = fr.label + (fr.exact ? '' : ' (nearest interval)');
    document.querySelectorAll('#layers input').forEach(function (box) {
      box.checked = state.layers.has(box.getAttribute('data-layer'));
    });
    sel.value = trajById.has(state.traj) ? state.traj : '';
    LAYERS.forEach(function (l) {
      var obj = layerObj[l];
      if (!obj) return;
      var want = state.layers.has(l) && available[l];
      if (want && !map.hasLayer(obj)) map.addLayer(obj);
      else if (!want && map.hasLayer(obj)) map.removeLayer(obj);
    });
    if (lastFrameDrawn !== state.frame) {
      flowLayer.redraw();
      coverageLayer.redraw();
      drawPlans();
      lastFrameDrawn = state.frame;
    }
    drawPrediction();
    showProbe();
    heatLegend();
    publishState();
    writeFragment();
  }

  function start() {
    writing = true;
    applyFragment();
    if (state.zoom !== null && state.c) map.setView([state.c[1], state.c[0]], state.zoom);
    else if (state.zoom !== null) map.setView(cellBounds.getCenter(), state.zoom);
    else map.fitBounds(cellBounds, { padding: [8, 8] });
    lastFrameDrawn = -1;
    render();
    writing = false;
    lastHash = location.hash.replace(/^#/, '');
  }
  start();
  map.on('moveend zoomend', function () { publishState(); writeFragment(); });
  window.addEventListener('hashchange', function () {
    if (location.hash.replace(/^#/, '') === lastHash) return;
    start();
  });
  stateEl.setAttribute('data-ready', '1');
})();
