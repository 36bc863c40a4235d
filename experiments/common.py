"""What every entry of experiments/ shares, written once (experiments/README.md).

- Where things are: ROOT, the data location (LHMP_DATA_DIR, default ROOT/datasets; docs/data.md),
  the ATC day's files, the ETH/UCY scene files, the lhmp binary.
- The splits: the held-out-person rule (ids divisible by 10 are the test persons of the person
  split, docs/formats.md), fold files of the training persons, and the guard of the tuning
  entries (`tuning()`: from then on `run` refuses any command that would read a test split).
- Running lhmp (`run`), configs (`write_yaml`, `read_yaml`, `set_key`), Markdown tables
  (`table`), atomic writes and the marker splice of the docs pages.
- The paired statistics: Student t (no SciPy), the paired t-test of two per-trajectory CSVs, a
  normal-approximation interval and the one-sided Wilcoxon signed-rank test.
"""
import csv
import glob
import json
import math
import os
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# --- where things are ----------------------------------------------------------------------------

ATC_DAY = "atc/trajectories_20121024_1hz"  # below the data location
ATC_BOUNDS = ["--bounds", "-60", "80", "-40", "20"]  # the published ATC bounds
ATC_UTC_OFFSET = ["--utc-offset-h", "9"]
# The five ETH/UCY scenes the shipped configs are tuned on, and the three no setting was tuned on.
SCENES = ["biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara02", "students003"]
HELD_SCENES = ["crowds_zara03", "students001", "uni_examples"]


def data_dir():
    return os.environ.get("LHMP_DATA_DIR") or os.path.join(ROOT, "datasets")


def atc_dir():
    return os.path.join(data_dir(), ATC_DAY)


def atc_mods():
    return os.path.join(data_dir(), "atc", "mods")


def authors_full_day_map():
    """The authors' full-day CLiFF-map of 2012-10-24 (built from every person: not held out)."""
    return os.path.join(atc_mods(), "cliff_map_20121024_full_day.csv")


def atc_files(side):
    """The ATC day's files: side "train", "test" or "" (all of them), sorted by name."""
    pattern = f"*_{side}.csv.gz" if side else "*.csv.gz"
    return sorted(glob.glob(os.path.join(atc_dir(), pattern)))


def ethucy_file(scene):
    return os.path.join(data_dir(), "eth_ucy", "sgan_format", "all_data", scene + ".txt")


def sgan(path):
    return ["--data", path, "--data-format", "sgan"]


def lhmp_binary(build=None):
    """The lhmp binary: BUILD/apps/lhmp where a build folder is given, else $LHMP (a binary or a
    folder holding one), else build/apps/lhmp."""
    if build:
        return os.path.join(build, "apps", "lhmp")
    path = os.environ.get("LHMP") or os.path.join(ROOT, "build", "apps", "lhmp")
    return os.path.join(path, "lhmp") if os.path.isdir(path) else path


def enter_root(*paths):
    """Work from the repository root, where the entries' relative paths (configs/...) and their
    environment's (OUT, LHMP) start. PATHS (command-line arguments, relative to the caller's
    folder) come back naming the same files from there."""
    here = os.path.realpath(os.getcwd()) == os.path.realpath(ROOT)
    fixed = [p if here or not p or os.path.isabs(p) else os.path.abspath(p) for p in paths]
    os.chdir(ROOT)
    return fixed


def argv(index, default):
    """sys.argv[INDEX], or DEFAULT where it is not given."""
    return sys.argv[index] if len(sys.argv) > index else default


def entry(out_default, positional=False):
    """The start of an entry: the repository root as the working folder, the lhmp binary and the
    output folder (made). From the environment (LHMP, OUT), or with POSITIONAL from the command
    line (BUILD_DIR OUT_DIR, default build and OUT_DEFAULT; $LHMP still wins over BUILD_DIR)."""
    if positional:
        build, out = enter_root(argv(1, "build"), argv(2, out_default))
        lhmp = lhmp_binary() if os.environ.get("LHMP") else lhmp_binary(build)
    else:
        enter_root()
        lhmp, out = lhmp_binary(), env("OUT", out_default)
    os.makedirs(out, exist_ok=True)
    return lhmp, out


def env(name, default):
    return os.environ.get(name) or default


def args_or(argv, default):
    """The command line's names, or the default list."""
    return list(argv) if argv else list(default)


# --- the splits ----------------------------------------------------------------------------------

PERSON_MODULUS = 10  # the person split: ids divisible by 10 are test persons (docs/formats.md)
VALIDATION_MODULUS = 7  # validation persons of a training side: ids divisible by 7


def is_test_person(person_id):
    """The held-out-person rule of the person split (`--persons test` of lhmp)."""
    return int(float(person_id)) % PERSON_MODULUS == 0


def training_rows(scene):
    """The split columns of the scene's rows of training persons; test persons are never read."""
    with open(ethucy_file(scene)) as f:
        for line in f:
            cols = line.split()
            if len(cols) >= 4 and not is_test_person(cols[1]):
                yield cols


def training_persons(scene, dst, shift=0):
    """DST: the scene's training persons (the others of the person split), ids shifted by SHIFT
    (so that `--person-modulus 7` holds out another seventh), written once; returns DST."""
    if not os.path.exists(dst):
        os.makedirs(os.path.dirname(dst) or ".", exist_ok=True)
        rows = []
        for cols in training_rows(scene):
            cols[1] = f"{int(float(cols[1])) + shift}.0"
            rows.append("\t".join(cols) + "\n")
        atomic_write(dst, "".join(rows))
    return dst


def persons(side, modulus=VALIDATION_MODULUS):
    return ["--persons", side, "--person-modulus", str(modulus)]


_tuning = False


def tuning():
    """Declares the running entry a tuning procedure: from now on `run` refuses a command that
    names an ATC test file, or an ETH/UCY scene file other than as `--persons train` of the person
    split; tuning reads only validation data carved out of the training side."""
    global _tuning
    _tuning = True


def test_split_use(cmd):
    """Why CMD reads a test split, or None."""
    raw = os.path.realpath(os.path.join(data_dir(), "eth_ucy"))
    scene_files = [a for a in cmd if os.path.realpath(a).startswith(raw + os.sep)]
    for a in cmd:
        if a.endswith(("_test.csv.gz", "_test.csv")):
            return f"it names the ATC test file {a}"
        if os.path.basename(a) == "plan_pairs_holdout.yaml":
            return f"it names the held-out planning cases {a}"
    if scene_files:
        side = cmd[cmd.index("--persons") + 1] if "--persons" in cmd else None
        modulus = cmd[cmd.index("--person-modulus") + 1] if "--person-modulus" in cmd else "10"
        if side != "train" or int(modulus) != PERSON_MODULUS:
            return (f"it reads {scene_files[0]} other than as its training persons "
                    f"(--persons train of the person split)")
    return None


def run(cmd, quiet=False, echo=False, drop=None, log=None, check=True):
    """Runs CMD. quiet: its output only when it fails; drop: without the lines that start so;
    log: its output into that file. A failure ends the entry, naming the command (check=False:
    returns the exit status instead)."""
    cmd = [str(c) for c in cmd]
    if _tuning:
        why = test_split_use(cmd)
        if why:
            sys.exit(f"{prog()}: a tuning entry may not read a test split, and {why}: "
                     f"{' '.join(cmd)}")
    if echo:
        print("+ " + " ".join(cmd), file=sys.stderr, flush=True)
    if log:
        with open(log, "w") as f:
            r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    elif quiet or drop:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            sys.stderr.write(r.stdout)
        elif drop:
            sys.stdout.write("".join(l for l in r.stdout.splitlines(True)
                                     if not l.lstrip().startswith(drop)))
            sys.stdout.flush()
    else:
        sys.stdout.flush()
        r = subprocess.run(cmd)
    if r.returncode != 0 and check:
        sys.exit(f"{prog()}: failed (exit {r.returncode}): {' '.join(cmd)}"
                 + (f" (output in {log})" if log else ""))
    return r.returncode


def output(cmd):
    """CMD's standard output as text (its standard error passes); a failure ends the entry."""
    cmd = [str(c) for c in cmd]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"{prog()}: failed (exit {r.returncode}): {' '.join(cmd)}")
    return r.stdout


def nll(lhmp, map_path, data, json_path, per_sample=None, extra=(), quiet=False):
    """lhmp eval-nll of MAP_PATH on DATA (its arguments) into JSON_PATH (and PER_SAMPLE)."""
    run([lhmp, "eval-nll", *(["--quiet"] if quiet else []), "--map", map_path, *data, *extra,
         "--json", json_path, *(["--per-sample", per_sample] if per_sample else [])])


def compare_nll(lhmp, a_csv, b_csv, json_path, quiet=False):
    """lhmp compare-nll: d = NLL(B) − NLL(A) on the same samples, one-sided paired test."""
    run([lhmp, "compare-nll", *(["--quiet"] if quiet else []), a_csv, b_csv, "--json", json_path])


def timed_run(cmd):
    """Runs CMD; its wall and CPU (user + system of the child) seconds."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    run(cmd)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu}


def atc_validation_sides(lhmp, out):
    """The ATC forecaster tuning's validation split: (train files, fit side, validation side, NeMo
    map). Fit: persons of the *_train files with id % 7 != 0; validation: id % 7 == 0; the NeMo
    map of configs/atc/nemo.yaml on the fit side (NEMO_MAP, or trained into OUT if missing)."""
    train = atc_files("train")
    fit_side = ["--data", *train, "--persons", "train", "--person-modulus", "7"]
    val_side = ["--data", *train, "--persons", "test", "--person-modulus", "7"]
    nemo = os.environ.get("NEMO_MAP") or f"{out}/nemo_val.nemo"
    if not os.path.isfile(nemo):
        run([lhmp, "train", "--config", "configs/atc/nemo.yaml", *fit_side, "--out", nemo,
             "--threads", "2", "--quiet"])
    return train, fit_side, val_side, nemo


def atc_pool_models(lhmp, train, fit, nemo, forecaster):
    """The pool studies' validation models, trained where missing: NEMO, configs/atc/nemo.yaml on
    the FIT persons of the TRAIN files, and FORECASTER, `lhmp train-forecaster`'s defaults with
    that map on the same persons (seed 0, configs/atc/lhmp.yaml's grid, the ATC bounds)."""
    if not os.path.exists(nemo):
        run([lhmp, "train", "--config", "configs/atc/nemo.yaml", "--data", *train, *fit,
             "--out", nemo])
    if not os.path.exists(forecaster):
        run([lhmp, "train-forecaster", "--data", *train, *fit, "--map", nemo,
             "--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
             "--seed", "0", "--threads", "2", "--quiet", "--out", forecaster])


def cached_predict(lhmp, json_path, args):
    """The per-horizon scores of `lhmp predict ARGS --json JSON_PATH` (run, quietly, with 2 threads,
    only when JSON_PATH does not exist yet)."""
    if not os.path.exists(json_path):
        run([lhmp, "predict", *args, "--threads", "2", "--quiet", "--json", json_path], quiet=True)
    return load_json(json_path)["horizons"]


def calibrate_j(h, cvm, noisy):
    """`lhmp calibrate`'s objective J of per-horizon scores H against the deterministic CVM's and the
    noisy CVM's on the same windows: the mean over the horizons of ADE / ADE(cvm) + minADE /
    minADE(noisy) + 0.1 x (KDE-NLL - KDE-NLL(noisy))."""
    return mean([x["ade_mean"] / c["ade_mean"] + x["ade_min_k"] / n["ade_min_k"] +
                 0.1 * (x["kde_nll_mean"] - n["kde_nll_mean"]) for x, c, n in zip(h, cvm, noisy)])


def prog():
    return os.path.splitext(os.path.basename(sys.argv[0]))[0]


# --- files, configs, tables ----------------------------------------------------------------------

def atomic_write(path, text):
    tmp = os.path.join(os.path.dirname(os.path.abspath(path)), "." + os.path.basename(path) + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def write_json(path, obj, indent=1):
    atomic_write(path, json.dumps(obj, indent=indent))


def load_json(path):
    """The JSON at PATH, or None where there is none."""
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None


def yaml_value(v, number=str):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(number(x) for x in v) + "]"
    return str(v)


def yaml_text(cfg, number=str):
    """The two-level YAML (section: / key: value) of {section: {key: value}}."""
    lines = []
    for section, keys in cfg.items():
        lines.append(f"{section}:")
        lines += [f"  {k}: {yaml_value(v, number)}" for k, v in keys.items()]
    return "\n".join(lines) + "\n"


def write_yaml(path, cfg, number=str):
    atomic_write(path, yaml_text(cfg, number))


def read_yaml(path):
    """The flat two-level YAML that lhmp writes (section: / key: value; lists of numbers)."""
    cfg, sec = {}, None
    for line in open(path):
        if not line.strip():
            continue
        if not line.startswith(" "):
            sec = line.strip().rstrip(":")
            cfg[sec] = {}
            continue
        k, v = (s.strip() for s in line.split(":", 1))
        if v.startswith("["):
            v = [float(x) for x in v.strip("[]").split(",")]
        cfg[sec][k] = v
    return cfg


def deep_copy(cfg):
    return json.loads(json.dumps(cfg))


def set_key(text, key, value):
    """TEXT (a config) with KEY ("key" at the top level, "section.key" inside a section) set to
    VALUE: the key's line replaced (its comment dropped), or added at the end of its section (at
    the end of the file for a top-level key). VALUE None removes the line; a callable gets the old
    value (text) and returns the new one."""
    section, name = key.split(".", 1) if "." in key else (None, key)
    prefix = ("  " if section else "") + name + ":"
    lines = text.splitlines()
    cur, found, end = None, False, None
    for i, line in enumerate(lines):
        top = bool(line) and not line.startswith((" ", "#"))
        if top:
            if section is not None and cur == section and end is None:
                end = i
            cur = line.split(":", 1)[0].strip()
        mine = top if section is None else (cur == section and line.startswith("  "))
        if mine and line.startswith(prefix):
            old = line.split(":", 1)[1].split("#")[0].strip()
            new = value(old) if callable(value) else value
            lines[i] = None if new is None else prefix + " " + yaml_value(new)
            found = True
    if section is not None and f"{section}:" not in lines:
        sys.exit(f"{prog()}: no section {section} in the config to set {key} in")
    if end is None:
        end = len(lines)
        while end > 0 and not (lines[end - 1] or "").strip():
            end -= 1
    if not found and callable(value):
        sys.exit(f"{prog()}: no {key} in the config to change")
    if not found and value is not None:
        lines.insert(end, prefix + " " + yaml_value(value))
    return "\n".join(l for l in lines if l is not None) + "\n"


def table(header, rows=()):
    """A Markdown table: the header cells, the rule, one line per row of cells."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return out + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]


def svg_plot(size, margins, x_range, y_range, labels, ticks=4, formats=(".0f", ".3f")):
    """The start of an SVG plot of SIZE (W, H) with MARGINS (L, B, T, R): the white page, the axes,
    their LABELS (x, y, title) and TICKS + 1 tick labels over X_RANGE and Y_RANGE in FORMATS.
    Returns the lines and the maps sx, sy of data to page coordinates (y clipped at the top);
    `write_svg` closes and writes them."""
    (W, H), (L, B, T, R) = size, margins
    (x0, x1), (y0, y1) = x_range, y_range
    sx = lambda x: L + (x - x0) / (x1 - x0) * (W - L - R)  # noqa: E731
    sy = lambda y: H - B - (min(y, y1) - y0) / (y1 - y0) * (H - B - T)  # noqa: E731
    xlabel, ylabel, title = labels
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>',
           f'<text x="{(L+W-R)/2}" y="{H-12}" text-anchor="middle">{xlabel}</text>',
           f'<text x="14" y="{(T+H-B)/2}" transform="rotate(-90 14 {(T+H-B)/2})" text-anchor="middle">{ylabel}</text>',
           f'<text x="{L}" y="18">{title}</text>']
    for i in range(ticks + 1):
        xv = x0 + (x1 - x0) * i / ticks
        yv = y0 + (y1 - y0) * i / ticks
        out.append(f'<text x="{sx(xv)}" y="{H-B+14}" text-anchor="middle">{xv:{formats[0]}}</text>')
        out.append(f'<text x="{L-6}" y="{sy(yv)+4}" text-anchor="end">{yv:{formats[1]}}</text>')
    return out, sx, sy


def write_svg(path, lines):
    atomic_write(path, "\n".join(lines + ["</svg>"]) + "\n")


def splice(doc, tables, name="online-tables", prog_name="online_summary"):
    """Replaces the part of DOC between "<!-- NAME:begin -->" and "<!-- NAME:end -->" with TABLES
    (atomically); exits naming DOC and the markers, DOC untouched, when they are missing."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    with open(doc) as f:
        text = f.read()
    if begin not in text or end not in text:
        sys.exit(f"{prog_name}: {doc}: no '{begin}' ... '{end}' lines to replace")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    atomic_write(doc, head + begin + "\n" + tables + end + tail)


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def scene_pooled(res, name, key, idx, scenes, seeds):
    """The window-weighted mean of res[scene][f"{name}_seed{seed}"][key][idx] over the scenes
    (weights: that entry's "n"[idx]), then the mean over the seeds."""
    vals = []
    for seed in seeds:
        rows = [res[s][f"{name}_seed{seed}"] for s in scenes]
        vals.append(sum(r[key][idx] * r["n"][idx] for r in rows) / sum(r["n"][idx] for r in rows))
    return mean(vals)


# --- the paired statistics -----------------------------------------------------------------------

def _betacf(a, b, x):
    m_max, eps = 300, 3e-14
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
    h = d
    for m in range(1, m_max + 1):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(c) > 1e-300 else 1e-300
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(c) > 1e-300 else 1e-300
        de = d * c
        h *= de
        if abs(de - 1.0) < eps:
            break
    return h


def betainc(a, b, x):
    """The regularised incomplete beta function (continued fraction)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1 - x)
    if x < (a + 1) / (a + b + 2):
        return math.exp(lbt) * _betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * _betacf(b, a, 1 - x) / b


def t_cdf(t, df):
    x = df / (df + t * t)
    tail = 0.5 * betainc(df / 2.0, 0.5, x)
    return 1.0 - tail if t > 0 else tail


def t_crit(df, p=0.975):
    lo, hi = 0.0, 50.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def load_traj(path, metric="ade"):
    """{(trajectory_index, horizon_s): metric} of the covered rows of a `lhmp predict
    --per-trajectory` CSV."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["covered"] == "1":
                out[(r["trajectory_index"], r["horizon_s"])] = float(r[metric])
    return out


def load_persons(path, metric="ade"):
    """{(person_id, horizon_s): mean metric over the person's covered windows} of the same CSV."""
    sums = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["covered"] == "1":
                t = sums.setdefault((r["person_id"], r["horizon_s"]), [0.0, 0])
                t[0] += float(r[metric])
                t[1] += 1
    return {k: v[0] / v[1] for k, v in sums.items()}


def compare(a, b):
    """Per horizon over the keys both dicts hold: {horizon: (n, mean A − B, CI low, CI high, p)},
    the 95 % interval of Student t and the one-sided p of "A smaller than B" (paired t-test)."""
    res = {}
    for h in sorted({h for _, h in a}, key=float):
        keys = [k for k in a if k[1] == h and k in b]
        d = [a[k] - b[k] for k in keys]
        n = len(d)
        if n < 2:
            continue
        m = sum(d) / n
        sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1))
        se = sd / math.sqrt(n)
        tc = t_crit(n - 1)
        p = t_cdf(m / se, n - 1) if se > 0 else (0.0 if m < 0 else 1.0)
        res[h] = (n, m, m - tc * se, m + tc * se, p)
    return res


def at_horizon(res, horizon_s):
    """The entry of a `compare` result at HORIZON_S, or None."""
    key = next((k for k in res if float(k) == horizon_s), None)
    return res[key] if key else None


def ci95_normal(d):
    """(mean, low, high) of D's 95 % interval by the normal approximation (large n)."""
    n = len(d)
    m = sum(d) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1)) if n > 1 else float("nan")
    se = sd / math.sqrt(n)
    return m, m - 1.96 * se, m + 1.96 * se


def normal_sf(z):
    return 0.5 * math.erfc(z / math.sqrt(2.0))


def wilcoxon_greater(diffs):
    """One-sided Wilcoxon signed-rank test of H1: the differences tend to be > 0 (zeros dropped,
    normal approximation with tie correction, continuity-corrected)."""
    d = [x for x in diffs if x != 0]
    n = len(d)
    if n == 0:
        return {"n_nonzero": 0, "w_plus": 0.0, "p": 1.0}
    order = sorted(range(n), key=lambda i: abs(d[i]))
    ranks = [0.0] * n
    i, tie_term = 0, 0.0
    while i < n:
        j = i
        while j + 1 < n and abs(d[order[j + 1]]) == abs(d[order[i]]):
            j += 1
        r = 0.5 * (i + j) + 1.0
        for k in range(i, j + 1):
            ranks[order[k]] = r
        t = j - i + 1
        tie_term += t ** 3 - t
        i = j + 1
    w_plus = sum(r for r, x in zip(ranks, d) if x > 0)
    mu = n * (n + 1) / 4.0
    var = n * (n + 1) * (2 * n + 1) / 24.0 - tie_term / 48.0
    z = (w_plus - mu - 0.5) / math.sqrt(var) if var > 0 else 0.0
    return {"n_nonzero": n, "w_plus": w_plus, "z": z, "p": normal_sf(z)}
