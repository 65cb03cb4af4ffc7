"""The paper's simulations: the experiments IV-A, V-A, V-B as data (paper) and their runner
(runner), and the V-C convergence study (study). Every run renders the bundled, seeded scenes
of `scenes.SCENES`; nothing is downloaded, and the same command gives the same numbers.
"""

from .paper import EXPERIMENTS, Run, Setup
from .runner import format_table, run_experiment, ssd
from .study import METHODS, StudyConfig, StudyConfigError, classify, format_rates, run_study, study_run, study_summary

__all__ = [
    "EXPERIMENTS",
    "METHODS",
    "Run",
    "Setup",
    "StudyConfig",
    "StudyConfigError",
    "classify",
    "format_rates",
    "format_table",
    "run_experiment",
    "run_study",
    "ssd",
    "study_run",
    "study_summary",
]
