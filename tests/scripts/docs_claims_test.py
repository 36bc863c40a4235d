#!/usr/bin/env python3
"""What the comments and docstrings say against what the code does (issue 37, item 8).

- experiments/predictor_tune.py: the start values its docstring names (beta, the velocity window, k)
  are those of its BASE (the code's start), and the docstring says they are fixed there, not read
  from configs/atc/lhmp.yaml (the script never reads that file).
- The NeMo coverage (intensity) is described as the count over the 95th percentile of the
  non-empty cells' counts (Coverage::referenceCount), nowhere as "count / largest count".
Usage: docs_claims_test.py SOURCE_DIR
"""
import ast
import pathlib
import re
import sys

src = pathlib.Path(sys.argv[1])
failures = []

# --- experiments/predictor_tune.py ---
text = (src / "experiments/predictor_tune.py").read_text()
tree = ast.parse(text)
doc = ast.get_docstring(tree) or ""
base = None
for node in tree.body:
    if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "BASE" for t in node.targets):
        base = ast.literal_eval(node.value)
if base is None:
    failures.append("predictor_tune.py: no BASE")
else:
    p = base["predictor"]
    flat = " ".join(doc.split())
    if re.search(r"descent from configs/atc/lhmp\.yaml", flat):
        failures.append("predictor_tune.py: the docstring says the descent starts from "
                        "configs/atc/lhmp.yaml; its start values are BASE")
    code = "\n".join(text.splitlines()[tree.body[0].end_lineno:])  # the source after the docstring
    if "configs/atc/lhmp.yaml" in code:
        failures.append("predictor_tune.py reads configs/atc/lhmp.yaml: describe that instead")
    for name, pattern, value in [("beta", r"beta (\S+?),", p["beta"]),
                                 ("velocity_sigma_steps", r"sigma (\S+?) steps",
                                  p["velocity_sigma_steps"]),
                                 ("num_rollouts", r"k = (\d+)", p["num_rollouts"]),
                                 ("observe_points", r"(\d+) observed points",
                                  base["evaluation"]["observe_points"])]:
        m = re.search(pattern, flat)
        if not m:
            failures.append(f"predictor_tune.py: the docstring names no start {name}")
        elif not re.fullmatch(r"[0-9.]+", m.group(1)) or float(m.group(1)) != float(value):
            failures.append(f"predictor_tune.py: the docstring starts {name} at {m.group(1)}, "
                            f"BASE at {value}")
    if "BASE" not in doc:
        failures.append("predictor_tune.py: the docstring does not point at BASE")

# --- the NeMo coverage's scale ---
coverage_files = [*sorted((src / "mod/nemo").rglob("*.[ch]pp")),
                  src / "apps/lhmp/ExportCommand.cpp",
                  src / "predictor/include/lhmp/predictor/Predictor.hpp",
                  src / "docs/nemo.md", src / "docs/predictor.md"]
for f in coverage_files:
    lines = f.read_text().splitlines()
    for i, line in enumerate(lines):
        window = " ".join(lines[max(0, i - 2):i + 1]).lower()
        if "coverage" in window and re.search(r"count\s*/\s*largest count|over the largest", line):
            failures.append(f"{f.relative_to(src)}:{i + 1}: NeMo coverage described as count / "
                            f"largest count (it is count / 95th percentile, capped at 1): {line.strip()}")

if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("OK")
