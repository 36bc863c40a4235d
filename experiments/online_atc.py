#!/usr/bin/env python3
"""The ATC online protocol of online NeMo (docs/results.md section 8; docs/results/online.md).

A model trained on hour 9's train file (configs/atc/nemo.yaml), then `lhmp update` with each later
hour's train file only (10, 11, 13, ..., 20 of 2012-10-24, in order; hour 12 has no train file and
gets no update, its test file is scored with the model after 11 and reported, not counted in the
goals). After every update the model is scored on that hour's test file and on every earlier
hour's (forgetting). References on the same samples: our Online CLiFF-map sequence
(configs/atc/online_cliff.yaml) and NeMo trained from scratch on hours 9..h (configs/atc/nemo.yaml)
at RETRAIN_HOURS. Chooses nothing: the update settings (configs/atc/online_nemo.yaml) were chosen
by experiments/online_tune.py on held-out persons of the train files.

    experiments/online_atc.py                       # into out/online (about 5-10 min on 2 cores)
    RETRAIN_20=results/nemo_atc/nemo.nemo experiments/online_atc.py   # reuse a model trained with
                                                    # nemo.yaml on all train files as the hour-20 retrain
    TUNE=1 ... experiments/online_atc.py            # = experiments/online_tune.py
env: LHMP, OUT, UPDATE_CONFIG (configs/atc/online_nemo.yaml), BASE_CONFIG (configs/atc/nemo.yaml),
RETRAIN_HOURS ("11 15 20"), RETRAIN_20, THREADS (2).
Resumable: training and updates continue from their checkpoints; a finished step is not redone.
Writes OUT/summary.json (experiments/online_summary.py) and OUT/online_nll.png.
"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

HOURS = list(range(9, 21))


def train_file(h):
    return os.path.join(common.atc_dir(), f"atc-1024-{h}_train.csv.gz")


def protocol(out, hours, retrain_hours, fit=(), score_side=(), scored_file=None):
    """The protocol into OUT over HOURS: FIT restricts the persons every model learns from,
    SCORE_SIDE those it is scored on, in SCORED_FILE(hour) (default the hour's test file)."""
    lhmp = common.lhmp_binary()
    update_cfg = common.env("UPDATE_CONFIG", "configs/atc/online_nemo.yaml")
    base_cfg = common.env("BASE_CONFIG", "configs/atc/nemo.yaml")
    retrain_20 = os.environ.get("RETRAIN_20", "")
    threads = common.env("THREADS", "2")
    scored_file = scored_file or (lambda h: os.path.join(common.atc_dir(), f"atc-1024-{h}_test.csv.gz"))
    fit, score_side = list(fit), list(score_side)
    os.makedirs(f"{out}/eval", exist_ok=True)

    def score(name, m, h):
        j = f"{out}/eval/{name}_h{h}.json"
        if os.path.isfile(j) and os.path.getmtime(j) > os.path.getmtime(m):
            return
        common.run([lhmp, "eval-nll", "--map", m, "--data", scored_file(h), *score_side,
                    *common.ATC_BOUNDS, "--threads", threads, "--json", j, "--quiet"], quiet=True)

    def train(files, m):
        common.run([lhmp, "train", "--config", base_cfg, "--data", *files, *fit, "--threads", threads,
                    "--out", m, "--resume", "--quiet"])

    print("online_atc: base model on hour 9", flush=True)
    if not os.path.isfile(f"{out}/nemo_9.nemo"):
        train([train_file(9)], f"{out}/nemo_9.nemo")
    prev = f"{out}/nemo_9.nemo"
    for h in hours:
        m = f"{out}/nemo_{h}.nemo"
        if h == 12:
            m = f"{out}/nemo_11.nemo"  # no train file: the model after 11 answers hour 12
        elif h != 9 and not os.path.isfile(m):
            past = [] if os.path.isfile(prev + ".replay") else ["--past-data", train_file(9)]
            # Wall and CPU seconds of the whole command (loading and writing included): on a shared
            # machine the wall time grows with the load, the CPU time (user + system) much less;
            # %M: peak memory [KiB].
            timer = (["/usr/bin/time", "-f", "%e %U %S %M", "-o", f"{out}/nemo_{h}.time"]
                     if os.access("/usr/bin/time", os.X_OK) else [])
            t0 = time.time()
            common.run([*timer, lhmp, "update", "--map", prev, *past, "--data", train_file(h), *fit,
                        "--config", update_cfg, "--threads", threads, "--out", m, "--resume",
                        "--quiet"], quiet=True)
            common.atomic_write(f"{out}/nemo_{h}.wall_s", f"{time.time() - t0}\n")
        prev = m
        for e in hours:  # the model after hour h on hour h and every earlier hour
            if e > h:
                break
            score(f"after{h}", m, e)
        nll = common.load_json(f"{out}/eval/after{h}_h{h}.json")["nll_mean"]
        print(f"online_atc: after hour {h:2d}: NLL {round(nll, 4)} on hour {h}", flush=True)

    print("online_atc: Online CLiFF-map sequence", flush=True)
    oc = f"{out}/online_cliff/atc_online_cliff.yaml"
    if not os.path.isfile(oc):
        os.makedirs(os.path.dirname(oc), exist_ok=True)
        common.run([lhmp, "build", "--type", "online-cliff", "--config", "configs/atc/online_cliff.yaml",
                    "--data", *common.atc_files("train"), *fit, "--out", oc, "--quiet"], quiet=True)
    for h in hours:
        score("online_cliff", oc, h)

    for h in retrain_hours:
        print(f"online_atc: retrain from scratch on hours 9..{h}", flush=True)
        m = f"{out}/retrain_{h}.nemo"
        if h == 20 and retrain_20:
            m = retrain_20
        elif not os.path.isfile(m):
            train([train_file(e) for e in hours if e <= h and e != 12], m)
        score("retrain", m, h)
    common.run([sys.executable, os.path.join(common.ROOT, "experiments", "online_summary.py"), out,
                *(["--retrain-20", retrain_20] if retrain_20 else [])])
    common.run([lhmp, "update-plot", "--summary", f"{out}/summary.json", "--png",
                f"{out}/online_nll.png", "--quiet"])


def main():
    if os.environ.get("TUNE"):
        from experiments import online_tune
        return online_tune.main()
    common.enter_root()
    protocol(common.env("OUT", "out/online"), HOURS,
             [int(h) for h in common.env("RETRAIN_HOURS", "11 15 20").split()])


if __name__ == "__main__":
    main()
