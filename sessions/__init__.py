"""sessions: a designer session's TOML spec and its SQLite result store."""

from __future__ import annotations

from sessions.spec import (
    SCHEMA_VERSION,
    CatalogueSpec,
    DesignSpec,
    FileRef,
    GeneratedTasks,
    ListedTask,
    RobotSpec,
    SelectionSpec,
    SessionSpec,
    SimulationSpec,
    SolverSpec,
    TasksSpec,
    TranscriptionSpec,
    WeightsSpec,
    per_joint,
    with_overrides,
)
from sessions.store import (
    ResultStore,
    open_store,
    software_versions,
    store_path_for,
)
from sessions.store_records import (
    IterationBuffer,
    RunInfo,
    RunStatus,
    StageRecord,
    StoredRun,
)
from sessions.toml_io import (
    MIGRATIONS,
    default_session,
    dump_session,
    load_session,
    save_session,
    session_from_text,
)

__all__ = [
    "MIGRATIONS",
    "SCHEMA_VERSION",
    "CatalogueSpec",
    "DesignSpec",
    "FileRef",
    "GeneratedTasks",
    "IterationBuffer",
    "ListedTask",
    "ResultStore",
    "RobotSpec",
    "RunInfo",
    "RunStatus",
    "SelectionSpec",
    "SessionSpec",
    "SimulationSpec",
    "SolverSpec",
    "StageRecord",
    "StoredRun",
    "TasksSpec",
    "TranscriptionSpec",
    "WeightsSpec",
    "default_session",
    "dump_session",
    "load_session",
    "open_store",
    "per_joint",
    "save_session",
    "session_from_text",
    "software_versions",
    "store_path_for",
    "with_overrides",
]
