#!/usr/bin/env python3
"""Long-term prediction on ETH/UCY (docs/results.md section 4; docs/results/predictor.md): per
scene, the held-out pedestrians of the person split (all_data/<scene>.txt, id % 10 == 0), observe
3.2 s (8 points), Δt 0.4 s, horizons 4.8 s and 12 s, k = 5 (configs/ethucy/lhmp.yaml); constant
velocity, NeMo and CLiFF maps built from the train pedestrians of the same scene
(experiments/nemo_ethucy.py and experiments/classical_ethucy.py). Chooses nothing: the config was
tuned on validation persons of the training persons (experiments/predictor_tune_ethucy.py,
experiments/predictor_cv_ethucy.py).

    NEMO_DIR=results/nemo_ethucy CLIFF_DIR=out/classical/ethucy experiments/predictor_ethucy.py [scene ...]
Map files: $NEMO_DIR/nemo_<scene>.nemo and $CLIFF_DIR/<scene>.lhmp (or <scene>_cliff.lhmp);
missing ones are skipped. OUT (default out/predictor/ethucy), SEED (42), LHMP.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import predictor_table  # noqa: E402


def main():
    lhmp, out = common.entry("out/predictor/ethucy")
    nemo_dir = common.env("NEMO_DIR", "results/nemo_ethucy")
    cliff_dir = common.env("CLIFF_DIR", "out/classical/ethucy")
    for s in common.args_or(sys.argv[1:], common.SCENES):
        args = [*common.sgan(common.ethucy_file(s)), "--persons", "test", "--config",
                "configs/ethucy/lhmp.yaml", "--seed", common.env("SEED", "42"), "--quiet"]
        cliff = f"{cliff_dir}/{s}.lhmp"  # or the name experiments/classical_ethucy.py writes
        if not os.path.exists(cliff):
            cliff = f"{cliff_dir}/{s}_cliff.lhmp"
        for kind, m in (("cvm", None), ("nemo", f"{nemo_dir}/nemo_{s}.nemo"), ("cliff", cliff)):
            if m and not os.path.exists(m):
                print(f"-- no {'NeMo' if kind == 'nemo' else 'CLiFF'} map for {s}")
                continue
            print(f"== {s} {kind}", flush=True)
            common.run([lhmp, "predict", *(["--map", m] if m else ["--predictor", "cvm"]), *args,
                        "--json", f"{out}/{s}_{kind}.json"])
    text = predictor_table.markdown(sorted(os.path.join(out, f) for f in os.listdir(out)
                                           if f.endswith(".json")))
    common.atomic_write(f"{out}/table.md", text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
