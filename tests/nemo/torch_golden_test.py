#!/usr/bin/python3
"""Golden test of `lhmp import-torch` against PyTorch (docs/import-torch.md).

    torch_golden_test.py LHMP NEMO_HEAD_DUMP SOURCE_DIR WORK_DIR

For each official NeMo model class (MoDGMMSirenHybridModel, MoDGMMSirenHybridModel_v2,
MoDGMMFeatureTimeModel, MoDGMMFeatureFFModel and the static MoDGMMFeatureModel) a PyTorch module with the official structure and
key names (written here from a reading of the official models.py) gets seeded random weights and
is saved as a state_dict (one of them wrapped under "model_state_dict"). `lhmp import-torch`
converts it; then

  (a) the 6J head values (raw and after the output activations) at query points, from
      nemo_head_dump, must equal torch's within 1e-5 (variances relative to max(1, |value|));
  (b) the per-sample NLL of 1 000 ATC test samples (data/atc/atc-1024-20_test.csv.gz, inside the
      bounds), from `lhmp eval-nll --per-sample`, must equal the official evaluation formula
      (covariance determinant and inverse, windings k = -1, 0, 1, density floor 1e-12) applied to
      torch's mixture parameters, within 1e-4.

Exit 77 (skip) when torch is missing or the ATC samples are absent.
"""

import csv
import gzip
import json
import math
import os
import subprocess
import sys

SKIP = 77


def skip(msg):
    print("SKIP: " + msg)
    sys.exit(SKIP)


try:
    import torch
    from torch import nn
except ImportError as e:
    skip("%s has no torch (%s); install python3-torch" % (sys.executable, e))

TWO_PI = 2 * math.pi
BOUNDS = (-60.0, 80.0, -40.0, 20.0)


# ---- the official structure (our reading of models.py) -------------------------------------

class Sine(nn.Module):
    """SineLayer: sin(w0 * Linear(x)), weights kept under `linear`."""

    def __init__(self, n_in, n_out, w0, first):
        super().__init__()
        self.w0 = w0
        self.linear = nn.Linear(n_in, n_out)
        bound = 1.0 / n_in if first else math.sqrt(6.0 / n_in) / w0
        with torch.no_grad():
            self.linear.weight.uniform_(-bound, bound)
            self.linear.bias.zero_()

    def forward(self, x):
        return torch.sin(self.w0 * self.linear(x))


def bilinear(grid, xh, yh, unit=False):
    H, W = grid.shape[0], grid.shape[1]
    if unit:  # MoDGMMFeatureModel: coordinate * (size - 1), fed x^, y^ in [-1, 1]
        u = xh * (W - 1)
        v = yh * (H - 1)
    else:
        u = (xh + 1) * 0.5 * (W - 1)
        v = (yh + 1) * 0.5 * (H - 1)
    i0 = torch.floor(u).long().clamp(0, W - 2)
    j0 = torch.floor(v).long().clamp(0, H - 2)
    fu = (u - i0.float()).unsqueeze(1)
    fv = (v - j0.float()).unsqueeze(1)
    return ((1 - fu) * (1 - fv) * grid[j0, i0] + (1 - fu) * fv * grid[j0 + 1, i0]
            + fu * (1 - fv) * grid[j0, i0 + 1] + fu * fv * grid[j0 + 1, i0 + 1])


def activate(raw, J):
    p = raw.view(raw.shape[0], J, 6)
    w = torch.softmax(p[:, :, 0], dim=-1)
    mr = torch.relu(p[:, :, 1])
    mt = p[:, :, 2] % TWO_PI
    var = torch.exp(torch.clamp(p[:, :, 3:5], -10, 10))
    r = 0.99 * torch.tanh(p[:, :, 5])
    return torch.stack([w, mr, mt, var[:, :, 0], var[:, :, 1], r], dim=-1)


class SirenHybrid(nn.Module):
    """MoDGMMSirenHybridModel (v2=False) and MoDGMMSirenHybridModel_v2 (v2=True)."""

    def __init__(self, H, W, C, J, v2):
        super().__init__()
        self.J = J
        self.feature_grid = nn.Parameter(torch.randn(H, W, C))
        if v2:
            self.xy_net = nn.Sequential(
                nn.Linear(2 + C, 128), nn.Dropout1d(0.5), nn.ReLU(), nn.LayerNorm(128),
                nn.Linear(128, 64), nn.Dropout1d(0.5), nn.ReLU(), nn.LayerNorm(64))
            self.net = nn.Sequential(Sine(1, 128, 30.0, True), Sine(128, 64, 1.0, False),
                                     nn.Dropout1d(0.5), nn.LayerNorm(64))
            self.film = nn.Sequential(nn.Linear(64, 128), nn.Dropout1d(0.5), nn.Tanh())
        else:
            self.xy_net = nn.Sequential(nn.Linear(2 + C, 128), nn.ReLU(), nn.Linear(128, 64),
                                        nn.ReLU())
            self.net = nn.Sequential(Sine(1, 128, 30.0, True), Sine(128, 64, 1.0, False))
            self.film = nn.Sequential(nn.Linear(64, 128), nn.Tanh())
        self.head = nn.Linear(64, 6 * J)
        with torch.no_grad():
            self.head.bias.copy_(torch.tensor([0.0, 0.1, 0.0, -1.386, -1.386, 0.0]).repeat(J))

    def raw(self, xh, yh, tau):
        f = bilinear(self.feature_grid, xh, yh)
        h_xy = self.xy_net(torch.cat([xh[:, None], yh[:, None], f], dim=-1))
        h_t = self.net((2 * tau - 1)[:, None])
        g, b = self.film(h_t).split(h_xy.shape[-1], dim=-1)
        return self.head((1 + 0.1 * g) * h_xy + b)


class Concat(nn.Module):
    """MoDGMMFeatureTimeModel (time grid) and MoDGMMFeatureFFModel (Fourier)."""

    def __init__(self, H, W, C, J, kind, K=24, Ft=16, F=4):
        super().__init__()
        self.J, self.kind, self.F = J, kind, F
        self.feature_grid = nn.Parameter(torch.randn(H, W, C))
        if kind == "grid":
            self.time_grid = nn.Parameter(torch.randn(K, Ft))
            n_t = Ft
        else:
            n_t = 2 * F
        self.net = nn.Sequential(nn.Linear(3 + C + n_t, 128), nn.ReLU(), nn.Linear(128, 64),
                                 nn.ReLU(), nn.Linear(64, 6 * J))

    def time_features(self, tau):
        if self.kind == "grid":
            K = self.time_grid.shape[0]
            pos = tau * K
            base = torch.floor(pos)
            k0 = base.long() % K
            a = (pos - base)[:, None]
            return (1 - a) * self.time_grid[k0] + a * self.time_grid[(k0 + 1) % K]
        freqs = 2.0 ** torch.arange(self.F, dtype=tau.dtype)
        ph = TWO_PI * tau[:, None] * freqs[None, :]
        return torch.cat([torch.sin(ph), torch.cos(ph)], dim=1)

    def raw(self, xh, yh, tau):
        f = bilinear(self.feature_grid, xh, yh)
        x = torch.cat([xh[:, None], yh[:, None], tau[:, None], f, self.time_features(tau)], dim=-1)
        return self.net(x)


class StaticFeature(nn.Module):
    """MoDGMMFeatureModel: no time; [x^, y^, f] -> (Linear, Dropout, ReLU, LayerNorm) x 2 -> head."""

    def __init__(self, H, W, C, J):
        super().__init__()
        self.J = J
        self.feature_grid = nn.Parameter(torch.randn(H, W, C))
        self.net = nn.Sequential(nn.Linear(2 + C, 128), nn.Dropout(0.5), nn.ReLU(), nn.LayerNorm(128),
                                 nn.Linear(128, 64), nn.Dropout(0.5), nn.ReLU(), nn.LayerNorm(64),
                                 nn.Linear(64, 6 * J))

    def raw(self, xh, yh, tau):
        f = bilinear(self.feature_grid, xh, yh, unit=True)
        return self.net(torch.cat([xh[:, None], yh[:, None], f], dim=-1))


def randomise_constants(model, gen):
    """The official init leaves LayerNorm gains 1, biases 0 and SIREN biases 0; give them random
    values so that a swapped or dropped one shows."""
    with torch.no_grad():
        for name, p in model.named_parameters():
            if name.endswith("bias") and torch.count_nonzero(p) == 0 or isinstance(
                    dict(model.named_modules()).get(name.rsplit(".", 1)[0]), nn.LayerNorm):
                p.add_(0.3 * torch.randn(p.shape, generator=gen))


# ---- the official NLL evaluation, on torch's mixture parameters -----------------------------

def official_nll(gmm, speed, heading):
    """gmm: (N, J, 6) float64 [w, mu_rho, mu_theta, var_rho, var_theta, r]."""
    w, ms, ma, vs, va, r = (gmm[:, :, k] for k in range(6))
    c12 = r * torch.sqrt(vs * va)
    det = torch.clamp(vs * va - c12 * c12, min=1e-12)
    i00, i01, i11 = va / det, -c12 / det, vs / det
    norm = TWO_PI * torch.sqrt(det)
    ds = speed[:, None] - ms
    da0 = (heading[:, None] - ma + math.pi) % TWO_PI - math.pi
    p = torch.zeros(speed.shape[0], dtype=torch.float64)
    for k in (-1, 0, 1):
        da = da0 + TWO_PI * k
        maha = ds * (i00 * ds + i01 * da) + da * (i01 * ds + i11 * da)
        p += torch.sum(w * torch.exp(-0.5 * maha) / norm, dim=1)
    return -torch.log(torch.clamp(p, min=1e-12))


# ---- the test -------------------------------------------------------------------------------

def normalise(x, y, t, time_mode, t_range):
    x0, x1, y0, y1 = BOUNDS
    xh = [2.0 * (v - x0) / (x1 - x0) - 1.0 for v in x]
    yh = [2.0 * (v - y0) / (y1 - y0) - 1.0 for v in y]
    if time_mode == "day":
        tau = [math.fmod(v, 86400.0) / 86400.0 for v in t]
    elif time_mode == "static":
        tau = [0.5 for v in t]
    else:
        tau = [(v - t_range[0]) / (t_range[1] - t_range[0]) for v in t]
    f = lambda a: torch.tensor(a, dtype=torch.float64).to(torch.float32)  # noqa: E731
    return f(xh), f(yh), f(tau)


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit("FAILED: %s (exit %d)" % (" ".join(cmd), r.returncode))
    return r.stdout


def write_config(path, model_kind, H, W, C, J, time_mode):
    enc = {"hybrid": "siren", "v2": "siren", "grid": "grid", "fourier": "fourier",
           "feature": "none"}[model_kind]
    with open(path, "w") as f:
        f.write("network:\n  grid_height: %d\n  grid_width: %d\n  grid_features: %d\n"
                "  time_encoding: %s\n  components: %d\n  layer_norm: %s\n  dropout: %s\n"
                % (H, W, C, enc, J, "true" if model_kind in ("v2", "feature") else "false",
                   "0.5" if model_kind == "v2" else "0.0"))
        if model_kind == "feature":
            f.write("  grid_index: unit\n")
        f.write("normalization:\n  bounds: [%g, %g, %g, %g]\n  time_mode: %s\n"
                % (BOUNDS + (time_mode,)))


def check_errors(lhmp, work, t_range):
    """Refusals of the command: each exits 1 with its message and writes no model file."""
    out = os.path.join(work, "refused.nemo")
    sd = SirenHybrid(8, 8, 4, 3, True).state_dict()
    v2_ckpt = os.path.join(work, "refused_v2.pt")
    torch.save(sd, v2_ckpt)
    module_ckpt = os.path.join(work, "refused_module.pt")
    torch.save(nn.Linear(2, 3), module_ckpt)
    hybrid_cfg = os.path.join(work, "refused_hybrid.yaml")
    write_config(hybrid_cfg, "hybrid", 8, 8, 4, 3, "day")
    linear_cfg = os.path.join(work, "refused_linear.yaml")
    write_config(linear_cfg, "v2", 8, 8, 4, 3, "linear")
    base = [lhmp, "import-torch", "--out", out]
    cases = [
        ("v2 keys, hybrid config", base + ["--checkpoint", v2_ckpt, "--config", hybrid_cfg], {},
         ["missing key 'xy_net.2.weight'", "unexpected key 'net.3.weight'",
          "the keys and shapes are those of MoDGMMSirenHybridModel_v2"]),
        ("pickled module", base + ["--checkpoint", module_ckpt, "--config", hybrid_cfg], {},
         ["torch.save(model.state_dict(), path)", "the checkpoint reader failed"]),
        ("linear time without --t-range", base + ["--checkpoint", v2_ckpt, "--config", linear_cfg],
         {}, ["needs --t-range T_MIN T_MAX"]),
        ("a reversed --t-range", base + ["--checkpoint", v2_ckpt, "--config", linear_cfg,
                                         "--t-range", "10", "5"],
         {}, ["--t-range = 10 5; must be finite T_MIN < T_MAX"]),
        ("a --t-range of 1e300 s", base + ["--checkpoint", v2_ckpt, "--config", linear_cfg,
                                           "--t-range", "0", "1e300"],
         {}, ["--t-range = 0 1e+300; must be finite T_MIN < T_MAX, at most 1e12 s apart"]),
        ("no such python", base + ["--checkpoint", v2_ckpt, "--config", hybrid_cfg, "--python",
                                   os.path.join(work, "no-python")], {},
         ["no such Python interpreter"]),
        ("no such helper", base + ["--checkpoint", v2_ckpt, "--config", hybrid_cfg],
         {"LHMP_TORCH_HELPER": os.path.join(work, "no-helper.py")}, ["LHMP_TORCH_HELPER = "]),
    ]
    bad = 0
    for name, cmd, env, expect in cases:
        if os.path.exists(out):
            os.unlink(out)
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           env=dict(os.environ, **env))
        missing = [e for e in expect if e not in r.stdout]
        ok = r.returncode == 1 and not missing and not os.path.exists(out)
        if not ok:
            bad += 1
            print("refusal '%s': exit %d, missing %s in:\n%s" % (name, r.returncode, missing,
                                                                 r.stdout))
        print("refusal %-32s %s" % (name, "ok" if ok else "FAIL"))
    leftovers = [f for f in os.listdir(work) if ".tensors." in f]
    if leftovers:
        bad += 1
        print("temporary tensor files left behind: %s" % leftovers)
    return bad


def main(argv):
    if len(argv) != 5:
        raise SystemExit(__doc__)
    lhmp, dump, src, work = argv[1:]
    os.makedirs(work, exist_ok=True)
    data = os.path.join(src, "data", "atc", "atc-1024-20_test.csv.gz")
    if not os.path.isfile(data):
        skip("no ATC test samples at " + data)
    rows = []
    with gzip.open(data, "rt") as f:
        for rec in csv.reader(f):
            t, pid, x, y, s, h = (float(v) for v in rec)
            if BOUNDS[0] <= x <= BOUNDS[1] and BOUNDS[2] <= y <= BOUNDS[3]:
                rows.append((t, int(pid), x, y, s, h % TWO_PI))
            if len(rows) == 1000:
                break
    if len(rows) < 1000:
        skip("fewer than 1000 ATC samples inside the bounds in " + data)
    samples = os.path.join(work, "samples.csv")
    with open(samples, "w") as f:
        for t, pid, x, y, s, h in rows:
            f.write("%r,%d,%r,%r,%r,%r\n" % (t, pid, x, y, s, h))
    # Query points: the samples' (x, y, t) and 300 seeded points spread over the area and the day
    # (grid cells, time bins, both sides of midnight).
    gen = torch.Generator().manual_seed(7)
    qx = [r[2] for r in rows] + (BOUNDS[0] + (BOUNDS[1] - BOUNDS[0]) * torch.rand(300, generator=gen, dtype=torch.float64)).tolist()
    qy = [r[3] for r in rows] + (BOUNDS[2] + (BOUNDS[3] - BOUNDS[2]) * torch.rand(300, generator=gen, dtype=torch.float64)).tolist()
    u = torch.rand(300, generator=gen, dtype=torch.float64)
    # Day mode: times over a whole day. Linear mode: times inside the trained range [t_min, t_max]
    # (far outside it the SIREN's ω0 = 30 turns float32 rounding of τ into 1e-5 differences).
    t_range = (min(r[0] for r in rows) - 600.0, max(r[0] for r in rows) + 600.0)
    qt_day = [r[0] for r in rows] + (1351036800.0 + 86400.0 * u).tolist()
    qt_lin = [r[0] for r in rows] + (t_range[0] + (t_range[1] - t_range[0]) * u).tolist()

    cases = [
        # kind, H, W, C, J, time mode, checkpoint container
        ("hybrid", 64, 64, 32, 3, "day", "model_state_dict"),
        ("v2", 32, 32, 32, 3, "linear", None),
        ("grid", 64, 64, 32, 3, "day", None),
        ("fourier", 16, 24, 8, 2, "day", "state_dict"),
        ("feature", 32, 32, 32, 3, "static", None),
    ]
    failures = 0
    summary = {}
    for i, (kind, H, W, C, J, time_mode, container) in enumerate(cases):
        torch.manual_seed(100 + i)
        if kind in ("hybrid", "v2"):
            model = SirenHybrid(H, W, C, J, kind == "v2")
        elif kind == "feature":
            model = StaticFeature(H, W, C, J)
        else:
            model = Concat(H, W, C, J, kind)
        randomise_constants(model, torch.Generator().manual_seed(200 + i))
        model.eval()
        ckpt = os.path.join(work, kind + ".pt")
        sd = model.state_dict()
        torch.save({container: sd, "epoch": 7} if container else sd, ckpt)
        cfg = os.path.join(work, kind + ".yaml")
        write_config(cfg, kind, H, W, C, J, time_mode)
        out = os.path.join(work, kind + ".nemo")
        cmd = [lhmp, "import-torch", "--checkpoint", ckpt, "--config", cfg, "--out", out]
        if time_mode == "linear":
            cmd += ["--t-range", repr(t_range[0]), repr(t_range[1])]
        run(cmd)

        # (a) head values
        qt = qt_day if time_mode == "day" else qt_lin
        points = os.path.join(work, kind + "_points.csv")
        with open(points, "w") as f:
            for x, y, t in zip(qx, qy, qt):
                f.write("%r,%r,%r\n" % (x, y, t))
        xh, yh, tau = normalise(qx, qy, qt, time_mode, t_range)
        with torch.no_grad():
            raw = model.raw(xh, yh, tau)
            gmm = activate(raw, J)
        dumped = os.path.join(work, kind + "_head.csv")
        run([dump, out, points, dumped])
        with open(dumped) as f:
            ours = torch.tensor([[float(v) for v in line.split(",")] for line in f],
                                dtype=torch.float64)
        D = 6 * J
        d_raw = (ours[:, :D] - raw.double()).abs().max().item()
        ours_gmm = ours[:, D:].view(-1, J, 6)
        ref = gmm.double()
        diff = (ours_gmm - ref).abs()
        dth = (ours_gmm[:, :, 2] - ref[:, :, 2]).abs()
        diff[:, :, 2] = torch.minimum(dth, TWO_PI - dth)  # μ_θ on the circle
        scale = torch.ones_like(ref)
        scale[:, :, 3:5] = torch.clamp(ref[:, :, 3:5].abs(), min=1.0)  # variances: relative
        d_gmm = (diff / scale).max().item()

        # (b) per-sample NLL
        js = os.path.join(work, kind + "_nll.json")
        per = os.path.join(work, kind + "_nll.csv")
        run([lhmp, "eval-nll", "--map", out, "--data", samples, "--json", js, "--per-sample", per,
             "--quiet"])
        with open(per) as f:
            ours_nll = torch.tensor([float(r["nll"]) for r in csv.DictReader(f)],
                                    dtype=torch.float64)
        n = len(rows)
        sp = torch.tensor([r[4] for r in rows], dtype=torch.float64)
        hd = torch.tensor([r[5] for r in rows], dtype=torch.float64)
        ref_nll = official_nll(gmm[:n].double(), sp, hd)
        d_nll = (ours_nll - ref_nll).abs().max().item()
        with open(js) as f:
            mean_ours = json.load(f)["nll_mean"]
        ok = d_raw <= 1e-5 and d_gmm <= 1e-5 and d_nll <= 1e-4 and ours_nll.numel() == n
        failures += 0 if ok else 1
        summary[kind] = {"points": len(qx), "max_abs_raw_head": d_raw, "max_gmm": d_gmm,
                         "samples": n, "max_abs_nll": d_nll, "nll_mean_torch":
                         ref_nll.mean().item(), "nll_mean_lhmp": mean_ours}
        print("%-8s %s  head raw %.2e, activated %.2e (tol 1e-5); NLL per sample %.2e (tol 1e-4); "
              "mean NLL torch %.6f, lhmp %.6f" % (kind, "ok  " if ok else "FAIL", d_raw, d_gmm,
                                                 d_nll, ref_nll.mean().item(), mean_ours))
    failures += check_errors(lhmp, work, t_range)
    with open(os.path.join(work, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
