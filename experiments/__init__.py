"""The experiments and tuning procedures of lhmp (experiments/README.md); common.py is shared."""
