#!/usr/bin/python3
"""The NeMo group's real ATC checkpoints through `lhmp import-torch` (docs/import-torch.md).

    torch_real_checkpoints_test.py LHMP SOURCE_DIR WORK_DIR [DEFAULT_DATA_DIR]

The two state_dicts of test-bai-cpu/hmpdiff (`scripts/get-data` installs them, optional, under
`checkpoints/hmpdiff/` of the data location: $LHMP_DATA_DIR, else DEFAULT_DATA_DIR (the build's
default), else SOURCE_DIR/datasets):

  siren_best.pt    MoDGMMSirenHybridModel, imported with configs/atc/nemo.yaml
  feature_best.pt  MoDGMMFeatureModel (static), imported with configs/atc/nemo_feature_static.yaml

Each is imported and scored by `lhmp eval-nll --per-sample` on the ATC test split
(atc/trajectories_20121024_1hz/*_test.csv.gz, bounds -60 80 -40 20: 69 846 samples). The same
state_dict is loaded into a PyTorch module written here from the published description of each
class (independent of lhmp's network), run with the normalisation the checkpoints were trained
with (x, y to [-1, 1] over the bounds; SIREN time t^ = 2 tau - 1 with tau the UTC time of day;
the feature model indexes its grid as x^ (W - 1), y^ (H - 1)), and its mixtures are scored by the
official evaluation formula in float64 (windings k = -1, 0, 1, density floor 1e-12). Checked:

  - every sample against the float32 forward (the checkpoints' own precision, as upstream runs
    them): |NLL lhmp - NLL reference| <= 1e-4;
  - the mean against the float32 and the float64 forward: |difference| <= 1e-5 each;
  - the means measured with upstream's own classes: 0.95584 (SIREN), 1.6215 (feature), to 1e-4;
  - the refusals: each checkpoint against the other's config is an error whose hint names only
    the class that really fits (keys and shapes).

Per sample, float32 itself is not closer to float64 than a few 1e-4 on these weights (SIREN's
omega0 = 30 amplifies the rounding of its first layer): torch's own float32 and float64 forward
differ by up to 2.6e-4 (SIREN) and 8e-5 (feature), while lhmp and torch in float32 agree within
2e-5. The largest float64 difference is printed for the record, not checked per sample.

Exit 77 (skip) without torch, without the checkpoints or without the ATC test files.
"""

import csv
import glob
import gzip
import json
import math
import os
import subprocess
import sys

SKIP = 77
BOUNDS = (-60.0, 80.0, -40.0, 20.0)
TWO_PI = 2.0 * math.pi
UPSTREAM_MEANS = {"siren": 0.95584, "feature": 1.6215}  # upstream's own classes (issue 39)


def skip(msg):
    print("SKIP: " + msg)
    sys.exit(SKIP)


try:
    import torch
    from torch import nn
except ImportError as e:
    skip("%s has no torch (%s); install python3-torch" % (sys.executable, e))


# ---- reference modules (float64), key names as the checkpoints' -----------------------------

def bilinear(grid, u, v):
    """grid (H, W, C); u, v continuous column / row positions. Lower corner clamped to
    [0, W - 2] x [0, H - 2], fractions not clamped (extrapolation outside)."""
    H, W = grid.shape[0], grid.shape[1]
    i0 = torch.floor(u).long().clamp(0, W - 2)
    j0 = torch.floor(v).long().clamp(0, H - 2)
    a = (u - i0.to(u.dtype))[:, None]
    b = (v - j0.to(v.dtype))[:, None]
    return ((1 - a) * (1 - b) * grid[j0, i0] + a * (1 - b) * grid[j0, i0 + 1]
            + (1 - a) * b * grid[j0 + 1, i0] + a * b * grid[j0 + 1, i0 + 1])


class SineLayer(nn.Module):
    def __init__(self, n_in, n_out, omega):
        super().__init__()
        self.omega = omega
        self.linear = nn.Linear(n_in, n_out)

    def forward(self, x):
        return torch.sin(self.omega * self.linear(x))


class SirenFilm(nn.Module):
    """Feature grid + spatial MLP, SIREN time branch (omega 30, 1), FiLM, linear head."""

    def __init__(self, H=64, W=64, C=32, J=3):
        super().__init__()
        self.J = J
        self.feature_grid = nn.Parameter(torch.zeros(H, W, C))
        self.xy_net = nn.Sequential(nn.Linear(2 + C, 128), nn.ReLU(), nn.Linear(128, 64), nn.ReLU())
        self.net = nn.Sequential(SineLayer(1, 128, 30.0), SineLayer(128, 64, 1.0))
        self.film = nn.Sequential(nn.Linear(64, 128), nn.Tanh())
        self.head = nn.Linear(64, 6 * J)

    def forward(self, xh, yh, tau):
        H, W = self.feature_grid.shape[0], self.feature_grid.shape[1]
        f = bilinear(self.feature_grid, (xh + 1) / 2 * (W - 1), (yh + 1) / 2 * (H - 1))
        h_xy = self.xy_net(torch.cat([xh[:, None], yh[:, None], f], dim=1))
        h_t = self.net((2 * tau - 1)[:, None])
        z = self.film(h_t)
        gamma, beta = 1 + 0.1 * z[:, :64], z[:, 64:]
        return self.head(gamma * h_xy + beta)


class StaticFeature(nn.Module):
    """Static: feature grid indexed at (x^ (W - 1), y^ (H - 1)), [x^, y^, f] -> Linear, Dropout,
    ReLU, LayerNorm (twice) -> head. `centered` switches to the (x^ + 1)/2 (W - 1) lookup (only to
    show how much the convention matters)."""

    def __init__(self, H=32, W=32, C=32, J=3):
        super().__init__()
        self.J = J
        self.centered = False
        self.feature_grid = nn.Parameter(torch.zeros(H, W, C))
        self.net = nn.Sequential(nn.Linear(2 + C, 128), nn.Dropout(0.5), nn.ReLU(), nn.LayerNorm(128),
                                 nn.Linear(128, 64), nn.Dropout(0.5), nn.ReLU(), nn.LayerNorm(64),
                                 nn.Linear(64, 6 * J))

    def forward(self, xh, yh, tau):
        H, W = self.feature_grid.shape[0], self.feature_grid.shape[1]
        if self.centered:
            u, v = (xh + 1) / 2 * (W - 1), (yh + 1) / 2 * (H - 1)
        else:
            u, v = xh * (W - 1), yh * (H - 1)
        f = bilinear(self.feature_grid, u, v)
        return self.net(torch.cat([xh[:, None], yh[:, None], f], dim=1))


def mixture(raw, J):
    p = raw.view(raw.shape[0], J, 6)
    w = torch.softmax(p[:, :, 0], dim=1)
    mu_r = torch.relu(p[:, :, 1])
    mu_t = torch.remainder(p[:, :, 2], TWO_PI)
    var = torch.exp(torch.clamp(p[:, :, 3:5], -10.0, 10.0))
    r = 0.99 * torch.tanh(p[:, :, 5])
    return w, mu_r, mu_t, var[:, :, 0], var[:, :, 1], r


def official_nll(params, speed, heading):
    w, ms, ma, vs, va, r = params
    c12 = r * torch.sqrt(vs * va)
    det = torch.clamp(vs * va - c12 * c12, min=1e-12)
    i00, i01, i11 = va / det, -c12 / det, vs / det
    norm = TWO_PI * torch.sqrt(det)
    ds = speed[:, None] - ms
    da0 = torch.remainder(heading[:, None] - ma + math.pi, TWO_PI) - math.pi
    p = torch.zeros(speed.shape[0], dtype=torch.float64)
    for k in (-1, 0, 1):
        da = da0 + TWO_PI * k
        maha = ds * (i00 * ds + i01 * da) + da * (i01 * ds + i11 * da)
        p = p + torch.sum(w * torch.exp(-0.5 * maha) / norm, dim=1)
    return -torch.log(torch.clamp(p, min=1e-12))


# ---- the test -------------------------------------------------------------------------------

def run(cmd, expect_fail=False):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if (r.returncode != 0) != expect_fail:
        print(r.stdout)
        raise SystemExit("FAILED: %s (exit %d)" % (" ".join(cmd), r.returncode))
    return r.stdout


def load_samples(files):
    """The raw rows inside the bounds, in file and row order (as eval-nll reads them)."""
    rows = []
    for path in files:
        with gzip.open(path, "rt") as f:
            for rec in csv.reader(f):
                t, _, x, y, s, h = (float(v) for v in rec)
                if BOUNDS[0] <= x <= BOUNDS[1] and BOUNDS[2] <= y <= BOUNDS[3]:
                    rows.append((t, x, y, s, h))
    return torch.tensor(rows, dtype=torch.float64)


def reference_nll(model, rows, dtype):
    """The model's forward in dtype on the normalised inputs (computed in float64, then cast, as
    upstream's numpy normalisation feeds its float32 model); the NLL in float64."""
    t, x, y, s, h = (rows[:, k] for k in range(5))
    x0, x1, y0, y1 = BOUNDS
    xh = 2 * (x - x0) / (x1 - x0) - 1
    yh = 2 * (y - y0) / (y1 - y0) - 1
    tau = torch.remainder(t, 86400.0) / 86400.0  # UTC time of day
    model = model.to(dtype)
    with torch.no_grad():
        raw = model(xh.to(dtype), yh.to(dtype), tau.to(dtype)).double()
    return official_nll(mixture(raw, model.J), s, torch.remainder(h, TWO_PI))


def main(argv):
    if len(argv) not in (4, 5):
        raise SystemExit(__doc__)
    lhmp, src, work = argv[1:4]
    os.makedirs(work, exist_ok=True)
    default_data = argv[4] if len(argv) == 5 else os.path.join(src, "datasets")
    data_dir = os.environ.get("LHMP_DATA_DIR") or default_data
    ckpt_dir = os.path.join(data_dir, "checkpoints", "hmpdiff")
    ckpts = {k: os.path.join(ckpt_dir, k + "_best.pt") for k in ("siren", "feature")}
    for p in ckpts.values():
        if not os.path.isfile(p):
            skip("no %s (scripts/get-data installs it, optional)" % p)
    files = sorted(glob.glob(os.path.join(data_dir, "atc", "trajectories_20121024_1hz",
                                          "*_test.csv.gz")))
    if not files:
        skip("no ATC test files under %s/atc/trajectories_20121024_1hz" % data_dir)
    rows = load_samples(files)
    n = rows.shape[0]
    print("ATC test split: %d files, %d samples inside the bounds" % (len(files), n))

    configs = {"siren": os.path.join(src, "configs", "atc", "nemo.yaml"),
               "feature": os.path.join(src, "configs", "atc", "nemo_feature_static.yaml")}
    classes = {"siren": "MoDGMMSirenHybridModel", "feature": "MoDGMMFeatureModel"}
    failures = 0
    summary = {"samples": n}
    for kind in ("siren", "feature"):
        out = os.path.join(work, kind + ".nemo")
        text = run([lhmp, "import-torch", "--checkpoint", ckpts[kind], "--config", configs[kind],
                    "--out", out])
        if "imported " + classes[kind] not in text:
            failures += 1
            print("%s: import did not name %s:\n%s" % (kind, classes[kind], text))
        js = os.path.join(work, kind + "_nll.json")
        per = os.path.join(work, kind + "_nll.csv")
        run([lhmp, "eval-nll", "--map", out, "--data"] + files +
            ["--bounds"] + [repr(b) for b in BOUNDS] + ["--json", js, "--per-sample", per,
                                                        "--quiet"])
        with open(per) as f:
            got = list(csv.DictReader(f))
        with open(js) as f:
            mean_ours = json.load(f)["nll_mean"]
        ours = torch.tensor([float(r["nll"]) for r in got], dtype=torch.float64)
        same_rows = len(got) == n and all(
            abs(float(g["t"]) - rows[i, 0].item()) < 1e-6 and
            abs(float(g["x"]) - rows[i, 1].item()) < 1e-9 for i, g in enumerate(got))

        model = SirenFilm() if kind == "siren" else StaticFeature()
        state = torch.load(ckpts[kind], map_location="cpu", weights_only=True)
        model.load_state_dict(state, strict=True)  # exactly the checkpoint's keys and shapes
        model.eval()
        ref = reference_nll(model, rows, torch.float32)
        ref64 = reference_nll(model, rows, torch.float64)
        big = float("inf")
        d = (ours - ref).abs().max().item() if same_rows else big
        d64 = (ours - ref64).abs().max().item() if same_rows else big
        d_mean = abs(mean_ours - ref.mean().item())
        d_mean64 = abs(mean_ours - ref64.mean().item())
        d_up = abs(mean_ours - UPSTREAM_MEANS[kind])
        ok = same_rows and d <= 1e-4 and d_mean <= 1e-5 and d_mean64 <= 1e-5 and d_up <= 1e-4
        failures += 0 if ok else 1
        entry = {"class": classes[kind], "nll_mean_lhmp": mean_ours,
                 "nll_mean_reference_float32": ref.mean().item(),
                 "nll_mean_reference_float64": ref64.mean().item(),
                 "max_abs_nll_per_sample_float32": d, "max_abs_nll_per_sample_float64": d64,
                 "upstream_mean": UPSTREAM_MEANS[kind]}
        print("%-7s %s  %s: mean NLL lhmp %.6f, reference float32 %.6f (|d| %.1e), float64 %.6f "
              "(|d| %.1e; tol 1e-5), upstream %.5f (|d| %.1e, tol 1e-4); per sample max |d| "
              "%.2e (float32, tol 1e-4), %.2e (float64, not checked)%s"
              % (kind, "ok  " if ok else "FAIL", classes[kind], mean_ours, ref.mean().item(),
                 d_mean, ref64.mean().item(), d_mean64, UPSTREAM_MEANS[kind], d_up, d, d64,
                 "" if same_rows else "; the per-sample rows differ from the test files'"))
        if kind == "feature":  # for the record: the same weights with the centered lookup
            model.centered = True
            entry["nll_mean_reference_centered_lookup"] = reference_nll(
                model, rows, torch.float32).mean().item()
            print("        (the same weights with the centered lookup (x^ + 1)/2 (W - 1): %.4f)"
                  % entry["nll_mean_reference_centered_lookup"])
        summary[kind] = entry

    # Each checkpoint against the other's config: refused, the hint naming only the class whose
    # keys and shapes fit.
    refused = os.path.join(work, "refused.nemo")
    # `wrong`: the class of like key names whose shapes do not fit (the old hint named it).
    for kind, other, wrong in (("feature", "siren", "MoDGMMFeatureFFModel"),
                               ("siren", "feature", "MoDGMMSirenHybridModel_v2")):
        text = run([lhmp, "import-torch", "--checkpoint", ckpts[kind], "--config", configs[other],
                    "--out", refused], expect_fail=True)
        hints = [line.strip() for line in text.splitlines() if "the keys and shapes are" in line]
        want = "the keys and shapes are those of %s: set " % classes[kind]
        ok = (len(hints) == 1 and hints[0].startswith(want) and wrong not in text
              and "does not fit " + classes[other] in text and not os.path.exists(refused))
        failures += 0 if ok else 1
        print("refusal %-7s with %-28s %s  %s" % (kind, os.path.basename(configs[other]),
                                                  "ok  " if ok else "FAIL",
                                                  hints[0] if hints else "(no hint)"))
        if not ok:
            print(text)
    with open(os.path.join(work, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
