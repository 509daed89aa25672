"""Weights, transcription, design bounds, solver and catalogue settings, validated as typed."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, VerticalScroll
from textual.message import Message
from textual.widgets import Input, Label, SelectionList, Static

from app.widgets.settings_fields import FIELDS, Field
from catalogues.families import group_names, in_group
from catalogues.records import Catalogue
from codesign.errors import CodesignError
from sessions import SessionSpec
from sessions.controller import check_settings


def _choices(catalogue: Catalogue | None) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """The family groups and motor families, and the finite nominal voltages, V, a catalogue
    offers (groups first: `catalogues.families`)."""
    if catalogue is None:
        return (), ()
    voltages = {motor.voltage for motor in catalogue.motors if math.isfinite(motor.voltage)}
    families = catalogue.motor_families
    groups = tuple(g for g in group_names() if any(in_group(f, g) for f in families))
    return (*groups, *(f for f in families if f not in groups)), tuple(sorted(voltages))


class SettingsPanel(VerticalScroll):
    """A form over the session; each valid change posts `SettingsEdited` with the new spec."""

    @dataclass
    class SettingsEdited(Message):
        """The user changed a setting; `spec` passed the engine's checks."""

        spec: SessionSpec
        field: str = "settings"
        """The label of the field changed (one field's edits undo together)."""

    def __init__(self, catalogue: Catalogue | None, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.spec: SessionSpec | None = None
        self.joint_count: int | None = None
        self.families, self.voltages = _choices(catalogue)

    def compose(self) -> ComposeResult:
        yield Static("", id="settings-error", classes="field-error", markup=False)
        for field in FIELDS:
            with Horizontal(classes="field"):
                yield Label(field.label, classes="field-label")
                yield Input(id=f"setting-{field.key}", classes="field-input", compact=True)
        yield Label(
            "Motor families or groups to fit on and select from (none ticked: the EC flat motors)",
            classes="section-title",
        )
        yield SelectionList[str](*((f, f) for f in self.families), id="setting-families")
        yield Label("Nominal voltages, V (none ticked: all)", classes="section-title")
        yield SelectionList[float](*((f"{v:g} V", v) for v in self.voltages), id="setting-voltages")

    def set_catalogue(self, catalogue: Catalogue | None) -> None:
        """Offer the families and voltages of another catalogue (the session's files changed);
        call `show` afterwards to tick the session's."""
        self.families, self.voltages = _choices(catalogue)
        with self.prevent(SelectionList.SelectedChanged):
            families = self.query_one("#setting-families", SelectionList)
            families.clear_options()
            families.add_options((f, f) for f in self.families)
            voltages = self.query_one("#setting-voltages", SelectionList)
            voltages.clear_options()
            voltages.add_options((f"{v:g} V", v) for v in self.voltages)

    def show(self, spec: SessionSpec, joint_count: int | None) -> None:
        """Put the session's values in the form (without posting edits)."""
        self.spec, self.joint_count = spec, joint_count
        with self.prevent(Input.Changed, SelectionList.SelectedChanged):
            for field in FIELDS:
                field_input = self.query_one(f"#setting-{field.key}", Input)
                field_input.value = field.read(spec)
                field_input.remove_class("-invalid")
            families = self.query_one("#setting-families", SelectionList)
            families.deselect_all()
            for family in spec.catalogue.motor_families:
                if family in self.families:
                    families.select(family)
            voltages = self.query_one("#setting-voltages", SelectionList)
            voltages.deselect_all()
            for voltage in spec.catalogue.voltages:
                if voltage in self.voltages:
                    voltages.select(voltage)
        self.query_one("#settings-error", Static).update("")

    @property
    def refused(self) -> tuple[str, ...]:
        """Labels of the fields whose typed value was refused (the spec keeps the old one)."""
        return tuple(
            field.label
            for field in FIELDS
            if self.query_one(f"#setting-{field.key}", Input).has_class("-invalid")
        )

    def _field(self, key: str) -> Field:
        return next(field for field in FIELDS if field.key == key)

    @on(Input.Changed)
    def _typed(self, event: Input.Changed) -> None:
        if self.spec is None or event.input.id is None:
            return
        event.stop()
        field = self._field(event.input.id.removeprefix("setting-"))
        error = self.query_one("#settings-error", Static)
        try:
            candidate = field.write(self.spec, event.value)
            check_settings(candidate, self.joint_count)
        except CodesignError as problem:
            event.input.add_class("-invalid")
            error.update(f"{field.label}: refused: {problem.message}")
            return
        except ValueError as problem:
            event.input.add_class("-invalid")
            error.update(f"{field.label}: refused: {problem}")
            return
        event.input.remove_class("-invalid")
        error.update("")
        self._apply(candidate, field.label)

    @on(SelectionList.SelectedChanged)
    def _ticked(self, event: SelectionList.SelectedChanged) -> None:
        event.stop()
        if self.spec is None:
            return
        families = tuple(self.query_one("#setting-families", SelectionList).selected)
        voltages = tuple(self.query_one("#setting-voltages", SelectionList).selected)
        catalogue = dataclasses.replace(
            self.spec.catalogue, motor_families=families, voltages=voltages
        )
        self._apply(dataclasses.replace(self.spec, catalogue=catalogue), "catalogue choice")

    def _apply(self, spec: SessionSpec, field: str) -> None:
        self.spec = spec
        self.post_message(self.SettingsEdited(spec, field))
