"""Plots (matplotlib is imported only in this package).  Each function takes a result object."""
