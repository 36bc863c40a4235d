#!/usr/bin/env python3
"""The experiments layer (experiments/README.md) against its own rules, without the recordings:

- experiments/common.py: the held-out-person rule, the fold files of training persons (no test
  person in them), the tuning guard (a tuning entry may not read a test split, and says why),
  set_key on configs, the one-sided Wilcoxon signed-rank test against a hand computation;
- every entry: its docstring says what it chose ("Chose ...", with the rule) or "Chooses nothing";
  an entry that chose a default calls common.tuning(); no entry but common.py runs a subprocess or
  computes the person split (`% 10`); the README lists every entry, and each is executable;
- scripts/ holds the tools only (at most 13 entries at its top level).
Usage: experiments_test.py SOURCE_DIR
"""
import ast
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile

src = pathlib.Path(sys.argv[1]).resolve()
sys.path.insert(0, str(src))
from experiments import common  # noqa: E402

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


# --- the splits ---
check([common.is_test_person(i) for i in (0, 10, 20, 1, 7, 11, 99)] ==
      [True, True, True, False, False, False, False], "is_test_person: ids divisible by 10 test")
check(common.is_test_person("30.0") and not common.is_test_person("31.0"), "is_test_person on sgan text")

with tempfile.TemporaryDirectory() as tmp:
    scenes = os.path.join(tmp, "data", "eth_ucy", "sgan_format", "all_data")
    os.makedirs(scenes)
    with open(os.path.join(scenes, "tiny.txt"), "w") as f:
        for frame in (0, 10):
            for pid in (1, 7, 10, 13, 20):
                f.write(f"{frame}\t{pid}.0\t{pid * 0.5}\t{frame * 0.1}\n")
    os.environ["LHMP_DATA_DIR"] = os.path.join(tmp, "data")
    dst = common.training_persons("tiny", os.path.join(tmp, "fold", "tiny_f3.txt"), shift=3)
    rows = [line.split("\t") for line in open(dst).read().splitlines()]
    check(sorted({r[1] for r in rows}) == ["10.0", "16.0", "4.0"],
          f"training_persons: the ids 1, 7, 13 shifted by 3 (test ids 10, 20 dropped), got {rows}")
    check(rows[0] == ["0", "4.0", "0.5", "0.0"], f"training_persons keeps the other columns: {rows[0]}")

    # The tuning guard, on the commands a tuning entry might run.
    raw = common.ethucy_file("tiny")
    atc_test = os.path.join(common.atc_dir(), "atc-1024-9_test.csv.gz")
    refused = {
        "an ATC test file": ["lhmp", "predict", "--data", atc_test],
        "a scene's test persons": ["lhmp", "eval-nll", "--data", raw, "--persons", "test"],
        "a whole scene": ["lhmp", "train", "--data", raw],
        "a scene with another modulus": ["lhmp", "train", "--data", raw, "--persons", "train",
                                         "--person-modulus", "7"],
        "a scene's test time blocks": ["lhmp", "train", "--data", raw, "--block-side", "train"],
        "the held-out planning cases": ["lhmp", "plan", "--pairs", "configs/atc/plan_pairs_holdout.yaml"],
    }
    for what, cmd in refused.items():
        check(common.test_split_use(cmd) is not None, f"test_split_use accepts {what}: {cmd}")
    allowed = {
        "a scene's training persons": ["lhmp", "train", "--data", raw, "--persons", "train"],
        "validation persons of a fold file": ["lhmp", "eval-nll", "--data", dst, "--persons", "test",
                                              "--person-modulus", "7"],
        "ATC train files": ["lhmp", "predict", "--data",
                            os.path.join(common.atc_dir(), "atc-1024-9_train.csv.gz"),
                            "--persons", "test", "--person-modulus", "7"],
    }
    for what, cmd in allowed.items():
        check(common.test_split_use(cmd) is None,
              f"test_split_use refuses {what}: {common.test_split_use(cmd)}")
    # In a tuning entry, run() refuses before running anything and names the command.
    r = subprocess.run([sys.executable, "-c",
                        "import sys; sys.path.insert(0, sys.argv[1]); from experiments import common; "
                        "common.tuning(); common.run(['touch', sys.argv[2], sys.argv[3]])",
                        str(src), atc_test, os.path.join(tmp, "ran")],
                       capture_output=True, text=True, env=dict(os.environ))
    check(r.returncode != 0 and "may not read a test split" in r.stderr and atc_test in r.stderr
          and not os.path.exists(os.path.join(tmp, "ran")),
          f"run() in a tuning entry did not refuse an ATC test file: {r.returncode} {r.stderr!r}")

# --- configs ---
text = "# c\nplanner: astar_refine  # x\nw_c: 0.5\npredictor:\n  beta: 1.0\n  k: 5\nevaluation:\n  a: 1\n"
t = common.set_key(text, "planner", "rrtstar")
t = common.set_key(t, "w_c", None)
t = common.set_key(t, "predictor.beta", lambda v: float(v) * 2)
t = common.set_key(t, "predictor.new_key", True)
t = common.set_key(t, "evaluation.a", 0)
t = common.set_key(t, "top_new", "x")
want = ("# c\nplanner: rrtstar\npredictor:\n  beta: 2.0\n  k: 5\n  new_key: true\nevaluation:\n  a: 0\n"
        "top_new: x\n")
check(t == want, f"set_key: {t!r} != {want!r}")
check(common.read_yaml.__doc__ and common.yaml_text({"s": {"a": [1, 2.5], "b": False}}) ==
      "s:\n  a: [1, 2.5]\n  b: false\n", "yaml_text")

# --- the Wilcoxon signed-rank test: d = 1, 2, 3, -1 (|1| tied: ranks 1.5, 1.5, 3, 4), W+ = 8.5,
# mean 5, variance 7.5 - (2^3 - 2) / 48 = 7.375, z = (8.5 - 5 - 0.5) / sqrt(7.375).
w = common.wilcoxon_greater([1, 2, 3, -1, 0])
z = 3 / math.sqrt(7.375)
check(w["n_nonzero"] == 4 and w["w_plus"] == 8.5 and abs(w["z"] - z) < 1e-12 and
      abs(w["p"] - 0.5 * math.erfc(z / math.sqrt(2))) < 1e-12, f"wilcoxon_greater: {w}")
m, lo, hi = common.ci95_normal([1.0, 2.0, 3.0])
check(m == 2.0 and abs(hi - lo - 2 * 1.96 / math.sqrt(3)) < 1e-12, "ci95_normal")

# --- the entries ---
exp = src / "experiments"
entries = sorted(p for p in [*exp.glob("*.py"), *(exp / "archive").glob("*.py")]
                 if p.name not in ("__init__.py", "common.py"))
readmes = (exp / "README.md").read_text() + (exp / "archive" / "README.md").read_text()
for p in entries:
    name = p.relative_to(exp)
    code = p.read_text()
    tree = ast.parse(code)
    doc = " ".join((ast.get_docstring(tree) or "").split())
    chose = re.search(r"(^|[.:;)] )Chose\b", doc) is not None
    check(chose or "Chooses nothing" in doc,
          f"{name}: the docstring says neither what it chose ('Chose ...') nor 'Chooses nothing'")
    if chose:
        check("common.tuning()" in code, f"{name} chose a default but never calls common.tuning()")
    body = "\n".join(code.splitlines()[tree.body[0].end_lineno:])
    check("import subprocess" not in body, f"{name} runs subprocesses itself (common.run does)")
    mods = [n for n in ast.walk(tree) if isinstance(n, ast.BinOp) and isinstance(n.op, ast.Mod)
            and isinstance(n.right, ast.Constant) and n.right.value == common.PERSON_MODULUS]
    check(not mods, f"{name}:{mods[0].lineno if mods else 0} computes the person split itself "
          "(% 10): common.is_test_person is the rule")
    check(f"`{name.name}`" in readmes, f"{name} is not listed in experiments/README.md")
    check(os.access(p, os.X_OK),
          f"{name} is not executable")

tops = sorted(f for f in os.listdir(src / "scripts") if f != "__pycache__")
check(len(tops) <= 13, f"scripts/ holds {len(tops)} entries (at most 13): {tops}")

if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"OK ({len(entries)} entries)")
