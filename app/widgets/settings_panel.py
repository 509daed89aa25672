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

from app.widgets.field_terms import in_field_terms
from app.widgets.settings_fields import FIELDS, Field
from app.widgets.tick_list import TickList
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
    """A form over the session. A text field's text is checked as typed and committed when
    the field is left (`FieldLeft`; the screen calls `commit`); ticks post `SettingsEdited`."""

    @dataclass
    class SettingsEdited(Message):
        """The user changed a setting; `spec` passed the engine's checks."""

        spec: SessionSpec
        field: str = "settings"
        """The label of the field changed (one field's edits undo together)."""

    @dataclass
    class FieldLeft(Message):
        """A text field was left (Enter, or the focus went elsewhere): commit it
        (`commit`, from the screen, so that it applies before any later key)."""

        key: str

    def __init__(self, catalogue: Catalogue | None, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.spec: SessionSpec | None = None
        self.joint_count: int | None = None
        self.families, self.voltages = _choices(catalogue)
        self._refusals: dict[str, str] = {}
        """Field key -> why its text was refused."""

    def compose(self) -> ComposeResult:
        yield Static("", id="settings-error", classes="field-error", markup=False)
        for field in FIELDS:
            with Horizontal(classes="field"):
                yield Label(field.label_for(None), id=f"label-{field.key}", classes="field-label")
                yield Input(id=f"setting-{field.key}", classes="field-input", compact=True)
        yield Label(
            "Motor families or groups to fit on and select from (none ticked: the EC flat motors)",
            classes="section-title",
        )
        yield TickList[str](*((f, f) for f in self.families), id="setting-families")
        yield Label("Nominal voltages, V (none ticked: all)", classes="section-title")
        yield TickList[float](*((f"{v:g} V", v) for v in self.voltages), id="setting-voltages")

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
                self._input(field).value = field.read(spec)
                self.query_one(f"#label-{field.key}", Label).update(field.label_for(spec))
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
        self._refusals.clear()
        self._show_refusals()

    @property
    def refused(self) -> tuple[str, ...]:
        """Labels of the fields whose text was refused (the spec keeps the old value)."""
        return tuple(field.label_for(self.spec) for field in FIELDS if field.key in self._refusals)

    def _input(self, field: Field) -> Input:
        return self.query_one(f"#setting-{field.key}", Input)

    def _field(self, key: str) -> Field:
        return next(field for field in FIELDS if field.key == key)

    def _checked(self, spec: SessionSpec, field: Field, text: str) -> SessionSpec | None:
        """`spec` with `text` in `field` when the engine accepts it, else None (the refusal
        is noted for the field until its text passes)."""
        try:
            candidate = field.write(spec, text)
            check_settings(candidate, self.joint_count)
        except CodesignError as problem:
            self._refusals[field.key] = problem.message
            return None
        except ValueError as problem:
            self._refusals[field.key] = str(problem)
            return None
        self._refusals.pop(field.key, None)
        return candidate

    def _show_refusals(self) -> None:
        for field in FIELDS:
            self._input(field).set_class(field.key in self._refusals, "-invalid")
        self.query_one("#settings-error", Static).update(
            "\n".join(
                f"{field.label_for(self.spec)}: refused:"
                f" {in_field_terms(self._refusals[field.key])}"
                for field in FIELDS
                if field.key in self._refusals
            )
        )

    @on(Input.Changed)
    def _typed(self, event: Input.Changed) -> None:
        """Check the text as typed, commit nothing: "2" on the way to "23" is not a setting."""
        if self.spec is None or event.input.id is None:
            return
        event.stop()
        self._checked(self.spec, self._field(event.input.id.removeprefix("setting-")), event.value)
        self._show_refusals()

    @on(Input.Submitted)
    @on(Input.Blurred)
    def _left(self, event: Input.Submitted | Input.Blurred) -> None:
        """Enter, or the focus going elsewhere, commits the field's text if it passes."""
        if event.input.id is None or not event.input.id.startswith("setting-"):
            return
        event.stop()
        self.post_message(self.FieldLeft(event.input.id.removeprefix("setting-")))

    def commit(
        self, spec: SessionSpec, keys: tuple[str, ...] | None = None
    ) -> list[tuple[SessionSpec, str]]:
        """The edits of the fields (`keys`, None: all) whose text differs from `spec` and
        passes, applied one after the other: (session after the edit, field label) each.

        Fields refused before are checked again (another edit may have made them valid).
        """
        edits: list[tuple[SessionSpec, str]] = []
        for field in FIELDS:
            if keys is not None and field.key not in keys:
                continue
            text = self._input(field).value
            if text == field.read(spec):
                self._refusals.pop(field.key, None)
                continue
            candidate = self._checked(spec, field, text)
            if candidate is not None and candidate != spec:
                spec = candidate
                edits.append((spec, field.label_for(spec)))
        self.spec = spec
        self._show_refusals()
        return edits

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
