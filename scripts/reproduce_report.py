#!/usr/bin/env python3
"""Writes the reproduction report (markdown) from the JSON outputs of scripts/reproduce."""
import json, os, platform, subprocess, sys, datetime

R = sys.argv[1]

def load(*parts):
    p = os.path.join(R, *parts)
    return json.load(open(p)) if os.path.exists(p) else None

def cpu():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()

commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
print("# Reproduction report\n")
print(f"- date: {datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC; commit `{commit}`")
print(f"- machine: {cpu()}, {os.cpu_count()} hardware threads, {platform.platform()}\n")

print("## NLL on the ATC test split (paper Table 1; paper tests on other days)\n")
print("| map | n | NLL mean ± std | not found | d vs NeMo [95 % CI] | paper |")
print("|---|---|---|---|---|---|")
rows = [("NeMo", ("nemo_atc", "nemo.json"), None, "0.775 ± 2.052"),
        ("NeMo, published row split", ("nemo_atc", "nemo_rowsplit.json"), None, ""),
        ("hourly CLiFF-maps", ("classical", "nll_atc_cliff_hourly.yaml.json"), ("classical", "nemo_vs_atc_cliff_hourly.yaml.json"), "1.964 ± 4.953"),
        ("Online CLiFF-map", ("classical", "nll_atc_online_cliff.yaml.json"), ("classical", "nemo_vs_atc_online_cliff.yaml.json"), "1.527 ± 4.156"),
        ("STeF-map", ("classical", "nll_atc_stef.stef.json"), ("classical", "nemo_vs_atc_stef.stef.json"), "5.576 ± 9.314"),
        ("authors' hourly online CLiFF-maps", ("nemo_atc", "online_hourly.json"), ("nemo_atc", "nemo_vs_online_hourly.json"), ""),
        ("authors' full-day CLiFF-map (not held out)", ("nemo_atc", "cliff_full_day.json"), ("nemo_atc", "nemo_vs_cliff_full_day.json"), "")]
for name, nll, cmp_, paper in rows:
    j = load(*nll)
    if not j:
        print(f"| {name} | — | not run | | | {paper} |"); continue
    c = load(*cmp_) if cmp_ else None
    d = f"{c['diff_mean']:.3f} [{c['ci95_low']:.3f}, {c['ci95_high']:.3f}]" if c else "—"
    print(f"| {name} | {j['n']} | {j['nll_mean']:.3f} ± {j['nll_std']:.3f} | {j['not_found']} | {d} | {paper} |")

print("\n## Prediction at 60 s on the ATC test split (paper Table 3)\n")
print("| predictor | n | ADE [m] | FDE [m] | paper ADE / FDE |")
print("|---|---|---|---|---|")
paper = {"nemo": "5.08 / 10.97", "cliff_hourly": "5.45 / 11.45", "stef": "5.88 / 12.24"}
for name in ["cvm", "nemo", "cliff_hourly", "online_cliff", "stef", "cliff_full_day",
             "cvm_occupancy", "nemo_occupancy", "cliff_full_day_occupancy"]:
    j = load("predictor", name + ".json")
    if not j:
        continue
    h = [x for x in j["horizons"] if round(x["horizon_s"]) == 60]
    if h:
        h = h[0]
        print(f"| {name} | {h['n']} | {h['ade_mean']:.2f} ± {h['ade_std']:.2f} | {h['fde_mean']:.2f} ± {h['fde_std']:.2f} | {paper.get(name, '')} |")

b = load("bench", "nemo_bench.json")
if b:
    q = b.get("queries_per_s_both_cores", {})
    print("\n## Speed\n")
    print(f"- NeMo single query {b.get('single_query_latency_us', {}).get('median', float('nan')):.2f} µs; "
          f"batched network outputs at one time {q.get('head_outputs_one_shared_time', 0)/1e6:.2f} M/s (paper: 1.363e−6 s per query on a GPU)")
log = load("nemo_atc", "nemo.nemo.log.json")
if log and isinstance(log, dict) and "history" in log:
    secs = sum(e.get("seconds", 0) for e in log["history"])
    print(f"- NeMo training: {len(log['history'])} epochs in {secs/60:.1f} min (paper: 19.26 min on an RTX 3060)")
print("\nPictures: `flow_nemo_day.png`, `nll_nemo.png`, `predictor/*.png`, `planner_atc/`.")
