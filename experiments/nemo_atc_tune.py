#!/usr/bin/env python3
"""How configs/atc/nemo.yaml's regularisation was chosen (issue 13; docs/results/nemo.md, "ATC"):
each candidate is the shipped config with a few keys changed, trained on the ATC train files
(`lhmp train`; its validation split holds out whole persons of the train files, training.split:
person) and scored by its own best validation NLL (the log's best_validation_nll). No test file is
read (a tuning entry: common.tuning()); experiments/nemo_atc.py scores the choice once.

Chose the shipped `weight_decay: 0.01` (round 1: 0, 0.01, 0.1 without averaging) and then
`ema_decay: 0.999` (round 2: 0, 0.999, 0.9999 with weight decay 0.01) by the rule: the lowest
validation NLL of the round.

    experiments/nemo_atc_tune.py [NAME ...]     (default: every candidate; about 3 min each on 2 cores)
env: LHMP, OUT (default out/nemo_atc_tune), EPOCHS (default the config's 100), THREADS (2).
Writes OUT/<candidate>.{yaml,nemo,nemo.log.json} and OUT/tune.json; prints the table.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

# name -> (the rounds it is in, keys changed in configs/atc/nemo.yaml); round 1's choice, weight
# decay 0.01 without averaging, is round 2's ema_decay 0.
CANDIDATES = {
    "wd0": ((1,), {"training.weight_decay": 0, "training.ema_decay": 0}),
    "wd0.01": ((1, 2), {"training.ema_decay": 0}),
    "wd0.1": ((1,), {"training.weight_decay": 0.1, "training.ema_decay": 0}),
    "ema0.999": ((2,), {}),
    "ema0.9999": ((2,), {"training.ema_decay": 0.9999}),
}


def main():
    lhmp, out = common.entry("out/nemo_atc_tune")
    common.tuning()
    names = common.args_or(sys.argv[1:], CANDIDATES)
    epochs = ["--epochs", os.environ["EPOCHS"]] if os.environ.get("EPOCHS") else []
    with open("configs/atc/nemo.yaml") as f:
        shipped = f.read()
    rows = {}
    for name in names:
        rounds, changes = CANDIDATES[name]
        text = shipped
        for key, v in changes.items():
            text = common.set_key(text, key, v)
        cfg, model = f"{out}/{name}.yaml", f"{out}/{name}.nemo"
        common.atomic_write(cfg, text)
        common.run([lhmp, "train", "--config", cfg, "--data", *common.atc_files("train"), "--out",
                    model, "--threads", common.env("THREADS", "2"), *epochs, "--resume"],
                   drop="epoch ")
        log = common.load_json(model + ".log.json")
        rows[name] = {"rounds": list(rounds), "changes": changes, "validation": log["best_validation_nll"],
                      "best_epoch": log["best_epoch"]}
    chosen = {rnd: min((n for n in rows if rnd in rows[n]["rounds"]), key=lambda n: rows[n]["validation"])
              for rnd in sorted({k for r in rows.values() for k in r["rounds"]})}
    print("\n".join(common.table(
        ["rounds", "candidate", "validation NLL", "best epoch", "chosen in"],
        [[", ".join(map(str, r["rounds"])), n, f"{r['validation']:.4f}", r["best_epoch"],
          ", ".join(f"round {k}" for k, c in chosen.items() if c == n)] for n, r in rows.items()])))
    common.write_json(f"{out}/tune.json", {"chosen": chosen, "rows": rows})


if __name__ == "__main__":
    main()
