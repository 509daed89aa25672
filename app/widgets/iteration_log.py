"""The run log's iteration lines, with the columns the solver in use reports.

IPOPT reports every column of its own log; fatrop exposes no dual infeasibility, barrier
parameter or step length (`codesign.solvers.fatrop.probe`), so its lines leave those out
instead of printing dashes, and its violation column is the worst bound or constraint violation.
The decomposed co-design's lines are its outer iterations: the worst task's violation, the
projected gradient on the design (scaled, its stopping measure) and the trust radius (the
largest relative change of a mass or ratio the next step may make).
"""

from __future__ import annotations

import math

from app.number_format import number
from codesign.ocp.results import IterationReport

SOLVER_TITLES = {"fatrop": "fatrop", "ipopt": "IPOPT", "decomposed": "decomposed outer"}


def solver_title(solver: str) -> str:
    """The solver's name as its authors write it ("" stays "")."""
    return SOLVER_TITLES.get(solver, solver)


def log_header(solver: str) -> str:
    """The column header of `solver`'s iteration lines, led by the solver's name."""
    if solver == "fatrop":
        columns = f"{'iter':>5} {'objective':>12} {'violation':>9} {'time':>7}"
    elif solver == "decomposed":
        columns = (
            f"{'iter':>5} {'objective':>12} {'violation':>9} {'proj_grad':>9} {'radius':>9} "
            f"{'time':>7}"
        )
    else:
        columns = (
            f"{'iter':>5} {'objective':>12} {'inf_pr':>9} {'inf_du':>9} {'lg(mu)':>6} "
            f"{'alpha_pr':>9} {'time':>7}"
        )
    return f"{solver_title(solver) or 'solver'} iterations\n{columns}"


def log_line(report: IterationReport, solver: str) -> str:
    """One iteration in `solver`'s columns (a dash where a value is not finite)."""
    head = f"{report.iteration:>5} {number(report.objective, '>12.6g')} "
    if solver == "fatrop":
        return f"{head}{number(report.primal_infeasibility, '>9.2e')} {report.elapsed:>6.1f}s"
    if solver == "decomposed":
        return (
            f"{head}{number(report.primal_infeasibility, '>9.2e')} "
            f"{number(report.dual_infeasibility, '>9.2e')} {number(report.step_size, '>9.2e')} "
            f"{report.elapsed:>6.1f}s"
        )
    mu = math.log10(report.barrier_parameter) if report.barrier_parameter > 0 else math.nan
    return (
        f"{head}{number(report.primal_infeasibility, '>9.2e')} "
        f"{number(report.dual_infeasibility, '>9.2e')} {number(mu, '>6.1f')} "
        f"{number(report.step_size, '>9.2e')} {report.elapsed:>6.1f}s"
    )
