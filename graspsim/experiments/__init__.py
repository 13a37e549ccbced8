"""Batch grasp experiments: spec, per-key seeds, executors (local pool, Ray), results, report.

Modules: ``spec`` (experiment YAML, trial keys), ``seeds`` (per-key seeds), ``store``
(Parquet results), ``executors`` (local pool, Ray), ``runner`` (run and resume),
``report`` (report.md, HTML, plots). Nothing is imported here, so ``seeds`` stays light.
"""
