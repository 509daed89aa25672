"""Exact NLP derivatives built once on the expanded SX graph.

`nlpsol` can generate the Lagrangian Hessian itself, but on a graph of thousands of collocation
intervals its own generation took 14 s for 20 tasks (bench: build time), against about 2 s for
`casadi.hessian` on the same expanded expression. So the problem is expanded here, its gradient,
constraint Jacobian and upper-triangular Lagrangian Hessian are formed directly, and handed to
`nlpsol` as ready-made functions.
"""

from __future__ import annotations

import casadi as ca


def expanded_problem(problem: dict[str, ca.MX]) -> tuple[dict[str, ca.SX], dict[str, ca.Function]]:
    """SX version of an MX problem {x, p, f, g} and its `grad_f`, `jac_g`, `hess_lag` functions."""
    symbols = [problem["x"], problem["p"]]
    flat = ca.Function("nlp", symbols, [problem["f"], problem["g"]]).expand()
    x = ca.SX.sym("x", problem["x"].numel())
    p = ca.SX.sym("p", problem["p"].numel())
    f, g = flat(x, p)
    sigma, lam = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
    hessian = ca.triu(ca.hessian(sigma * f + ca.dot(lam, g), x)[0])
    derivatives = {
        "grad_f": ca.Function(
            "nlp_grad_f", [x, p], [f, ca.gradient(f, x)], ["x", "p"], ["f", "grad_f_x"]
        ),
        "jac_g": ca.Function(
            "nlp_jac_g", [x, p], [g, ca.jacobian(g, x)], ["x", "p"], ["g", "jac_g_x"]
        ),
        "hess_lag": ca.Function(
            "nlp_hess_l",
            [x, p, sigma, lam],
            [hessian],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        ),
    }
    return {"x": x, "p": p, "f": f, "g": g}, derivatives
