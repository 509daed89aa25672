"""The friction regressions of every friction model as plain-text table rows (a CLI's fit table).

One row per fitted quantity and model: the viscous and Coulomb power laws of `conservative` and
`paper`, and the efficiency law plus the motor's viscous drag of `efficiency`, with R^2 (log
space) and the data behind each.
"""

from __future__ import annotations

from collections.abc import Iterable

from catalogues.friction import FRICTION_MODELS, PAPER_PAIRINGS, FrictionModel, fit_friction
from catalogues.power_law import PowerLaw
from catalogues.records import Catalogue

FRICTION_TABLE_HEADER: tuple[str, ...] = ("model", "quantity", "law", "R^2", "count", "unit")


def _power_law_text(law: PowerLaw) -> str:
    text = f"{law.coefficient:.4g}"
    if law.mass_exponent:
        text += f" m^{law.mass_exponent:.3g}"
    if law.ratio_exponent:
        text += f" n^{law.ratio_exponent:.3g}"
    return text


def _model_rows(model: FrictionModel) -> list[tuple[str, ...]]:
    rows = [
        (
            model.kind,
            "d_v (motor side)",
            _power_law_text(model.viscous),
            f"{model.viscous.r_squared:.3f}",
            str(model.viscous.count),
            model.viscous.unit,
        )
    ]
    if model.efficiency is None:
        coulomb = model.coulomb
        rows.append(
            (
                model.kind,
                "d_c (motor side)",
                _power_law_text(coulomb),
                f"{coulomb.r_squared:.3f}",
                str(coulomb.count),
                coulomb.unit,
            )
        )
        return rows
    law = model.efficiency
    rows.append(
        (
            model.kind,
            "eta (gear efficiency)",
            law.formula,
            f"{law.r_squared:.3f}",
            str(law.count),
            "-",
        )
    )
    rows.append(
        (
            model.kind,
            "eta, ratio alone",
            f"n^-{law.ratio_only_exponent:.4g}" + (" (not kept)" if law.mass_exponent else ""),
            f"{law.r_squared_ratio_only:.3f}",
            str(law.count),
            "-",
        )
    )
    return rows


def friction_table_rows(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
) -> tuple[tuple[str, ...], ...]:
    """Rows (see `FRICTION_TABLE_HEADER`) of every friction model fitted on `catalogue`.

    Raises:
        CatalogueError: no data to fit one of the models.
    """
    chosen_families = list(families) if families is not None else None
    chosen_voltages = list(voltages) if voltages is not None else None
    rows: list[tuple[str, ...]] = []
    for kind in FRICTION_MODELS:
        model = fit_friction(
            catalogue, chosen_families, chosen_voltages, extra_pairings=PAPER_PAIRINGS, kind=kind
        )
        rows += _model_rows(model)
    return tuple(rows)
