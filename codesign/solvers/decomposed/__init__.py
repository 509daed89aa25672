"""The decomposed co-design: an outer trust-region step on the shared design over per-task
trajectory optimisations, solved in parallel (METHOD.md, "Solving it")."""

from codesign.solvers.decomposed.outer import OuterSettings, OuterStep

__all__ = ["OuterSettings", "OuterStep"]
