"""The paper's simulated experiments (IV-A to V-E, and ViSP's photometric example) as data
(paper), their runner (runner) and figures (figures). Every run renders the bundled, seeded
scenes of `app.scenes.SCENES`; nothing is downloaded, and the same command gives the same
numbers. The V-C convergence study is `app.study`.
"""

from .paper import EXPERIMENTS
from .runner import ExperimentSummary, RunResult, format_table, run_experiment
from .setup import Run, Setup

__all__ = ["EXPERIMENTS", "ExperimentSummary", "Run", "RunResult", "Setup", "format_table", "run_experiment"]
