"""Studies: orchestration over samplers, sizes, replicates and integrands."""

from pointillist.studies.convergence import ConvergenceStudy, Slope, convergence, fit_slope

__all__ = ["ConvergenceStudy", "Slope", "convergence", "fit_slope"]
