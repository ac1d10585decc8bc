"""Metrics, figures and pages: statistics (IQM, bootstrap intervals, ROC-AUC, weight diagnostics),
plots, the report tables, the results documents, and text escaped for a terminal."""
