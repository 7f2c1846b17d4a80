"""dnmm from Python: the scenarios, runs of the ideal and the physical engine, and their records.

The package is a thin layer over the Rust crates the command line runs (``dnmm._dnmm``): a
scenario is loaded and checked by the same code as ``dnmm check``, a run steps the same engines
with the same controller and limits as ``dnmm run``, and its records are the CSV ``dnmm run
--csv`` writes, column for column (docs/csv.md names and explains every column).

    >>> import dnmm
    >>> s = dnmm.Scenario.load("bounded-orientation", set={"simulation.duration_s": 5})
    >>> r = dnmm.run(s, engine="both")
    >>> r["physical"]["l_m"][-1], r["physical"].summary["converged"]

Errors in the input raise :class:`ScenarioError` (a ``ValueError``) with the command line's
message: the file, the field, the value and the accepted range.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _dnmm
from ._dnmm import ScenarioError

__all__ = ["Scenario", "ScenarioError", "Run", "Records", "Session", "run", "scenarios"]


def scenarios() -> list[str]:
    """The built-in scenarios' names, the default (``paper-orientation``) first."""
    return list(_dnmm.scenarios())


def _toml_value(value: Any, key: str) -> str:
    """A Python value written as the TOML value of an override (``--set key=value``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ScenarioError(f"set[{key!r}] = {value!r}: must be a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, Mapping):
        inner = ", ".join(f"{k} = {_toml_value(v, f'{key}.{k}')}" for k, v in value.items())
        return "{" + inner + "}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(v, key) for v in list(value)) + "]"
    if isinstance(value, np.generic):
        return _toml_value(value.item(), key)
    raise ScenarioError(
        f"set[{key!r}] = {value!r}: a {type(value).__name__} is not a scenario value "
        "(numbers, booleans, strings, lists and tables are)"
    )


def _overrides(set: Union[Mapping[str, Any], Sequence[str], None]) -> list[str]:
    if set is None:
        return []
    if isinstance(set, Mapping):
        return [f"{k}={_toml_value(v, k)}" for k, v in set.items()]
    if isinstance(set, str):
        return [set]
    return [str(o) for o in set]


class Scenario:
    """A scenario file or built-in, with overrides, checked as ``dnmm check`` checks it.

    Fields read as in the file: ``scenario["arm.gear_ratios"]``, ``scenario["limits"]`` (a
    table as a dict); :meth:`to_dict` and :meth:`to_toml` give all of it, every default
    written out.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self._dict: Optional[dict] = None

    @classmethod
    def load(
        cls,
        name_or_path: Union[str, os.PathLike, None] = None,
        set: Union[Mapping[str, Any], Sequence[str], None] = None,
    ) -> "Scenario":
        """Loads a built-in scenario by name, or a scenario file (``None``: the default).

        ``set`` overrides fields, as ``--set`` does: ``{"limits.u2_rad_s": 3}`` or
        ``["limits.u2_rad_s=3"]``. Raises :class:`ScenarioError` on anything ``dnmm check``
        refuses.
        """
        arg = None if name_or_path is None else os.fspath(name_or_path)
        return cls(_dnmm.Scenario._load(arg, _overrides(set)))

    @property
    def name(self) -> str:
        """The name messages use: the path, or ``<built-in NAME>``."""
        return self._inner.name

    @property
    def overrides(self) -> list[str]:
        """The overrides applied, as ``key=value``."""
        return list(self._inner.overrides)

    @property
    def warnings(self) -> list[str]:
        """What ``dnmm check`` warns about for this scenario."""
        return list(self._inner.warnings)

    def to_toml(self) -> str:
        """The scenario as TOML, every value written out; loading it gives the same scenario."""
        return self._inner.to_toml()

    def to_dict(self) -> dict:
        """The scenario as nested dicts under the file's keys."""
        if self._dict is None:
            self._dict = json.loads(self._inner._to_json())
        return json.loads(json.dumps(self._dict))

    def __getitem__(self, dotted: str) -> Any:
        node: Any = self.to_dict()
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                raise KeyError(f"{dotted!r}: the scenario has no field {part!r} there")
            node = node[part]
        return node

    def with_set(self, set: Union[Mapping[str, Any], Sequence[str]]) -> "Scenario":
        """This scenario with more overrides after its own."""
        arg = self.name
        if arg.startswith("<built-in ") and arg.endswith(">"):
            arg = arg[len("<built-in ") : -1]
        return Scenario(_dnmm.Scenario._load(arg, self.overrides + _overrides(set)))

    def __repr__(self) -> str:
        return repr(self._inner)


class Records(Mapping[str, np.ndarray]):
    """One engine's run: a read-only mapping from the CSV's column names to numpy arrays (one
    value per control tick), and the run's summary for this engine (:attr:`summary`)."""

    def __init__(self, engine: str, columns: list[str], values: np.ndarray, summary: dict) -> None:
        self.engine = engine
        self._columns = columns
        self._index = {c: i for i, c in enumerate(columns)}
        self._values = values
        self._values.setflags(write=False)
        self.summary = summary

    def __getitem__(self, column: str) -> np.ndarray:
        try:
            return self._values[self._index[column]]
        except KeyError:
            raise KeyError(
                f"{column!r}: no such column on the {self.engine} engine (see docs/csv.md)"
            ) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def ticks(self) -> int:
        """Number of control ticks recorded."""
        return self._values.shape[1]

    def to_pandas(self):
        """The records as a ``pandas.DataFrame`` (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Records.to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame({c: self[c] for c in self._columns})

    def __repr__(self) -> str:
        return f"<dnmm.Records {self.engine}: {self.ticks} ticks, {len(self)} columns>"


class Run(Mapping[str, Records]):
    """A finished run: ``run["ideal"]``, ``run["physical"]`` are each engine's :class:`Records`."""

    def __init__(self, raw: Any) -> None:
        self.viewer = None
        columns = list(raw.columns)
        summaries = {s["engine"]: s for s in json.loads(raw.summaries_json())}
        self._records: dict[str, Records] = {}
        for engine, rows, data in raw.records():
            values = np.frombuffer(data, dtype="<f8").reshape(len(columns), rows)
            self._records[engine] = Records(engine, columns, values, summaries.get(engine, {}))
        for engine in summaries:
            if engine not in self._records:
                empty = np.empty((len(columns), 0))
                self._records[engine] = Records(engine, columns, empty, summaries[engine])
        self.interrupted: bool = raw.interrupted
        #: The web viewer serving this run (``connect=True`` with no viewer to reach): open
        #: ``run.viewer.url`` in a browser; it serves until ``run.viewer.close()`` or until the
        #: run is garbage-collected. ``None`` otherwise.
        self.viewer = raw.web_viewer()

    def __getitem__(self, engine: str) -> Records:
        return self._records[engine]

    def __iter__(self) -> Iterator[str]:
        return iter(self._records)

    def __len__(self) -> int:
        return len(self._records)

    @property
    def summary(self) -> dict[str, dict]:
        """Per engine, the summary ``dnmm run`` prints (final errors, convergence, peaks,
        singular passages, the converged verdict)."""
        return {e: r.summary for e, r in self._records.items()}

    def to_pandas(self):
        """All engines' records in one ``pandas.DataFrame`` with an ``engine`` column, as the
        CSV has them."""
        import pandas as pd

        return pd.concat(
            [r.to_pandas().assign(engine=e) for e, r in self._records.items()], ignore_index=True
        )

    def __repr__(self) -> str:
        parts = ", ".join(f"{e}: {r.ticks} ticks" for e, r in self._records.items())
        return f"<dnmm.Run {parts}{' (interrupted)' if self.interrupted else ''}>"


Policy = Callable[[dict], Tuple[float, float]]


def run(
    scenario: Union[Scenario, str, None] = None,
    engine: str = "both",
    duration: Optional[float] = None,
    csv: Union[str, os.PathLike, None] = None,
    arm: Optional[Policy] = None,
    platform: Optional[Policy] = None,
    save: Union[str, os.PathLike, None] = None,
    connect: Union[str, bool, None] = None,
    log_every: int = 10,
) -> Run:
    """Runs ``scenario`` (a :class:`Scenario`, or a name or path to load) on ``engine``
    (``"ideal"``, ``"physical"`` or ``"both"``) as ``dnmm run`` does, for ``duration`` seconds
    (default: the scenario's), and returns each engine's records.

    ``arm`` and ``platform`` replace the scenario's arm law (and its strategy) and platform
    law with your own: each is called every control tick, on every engine, with the
    observation the Rust laws receive (a dict: ``x_m``, ``y_m``, ``theta_rad``,
    ``joints_rad``, the platform's ``l_m``, ``theta_err_rad``, ``s_m``, ``curvature_per_m``,
    ``platform_in_region``, the arm's ``l_m_arm``, ``theta_m_err_rad``, ``s_m_arm``,
    ``arm_in_region``, and the Jacobians ``k_l``, ``k_s``, ``ee_from_u``, ``ee_m``,
    ``theta_m_rad``) and returns ``(u1, u2)`` in rad/s, or ``(v, omega)`` in m/s and rad/s; the
    scenario's actuator limits apply after it, and the records are logged as for the built-in
    laws. An exception it raises stops the run and is raised here, with the records up to there
    as its ``run`` attribute.

    ``save`` records the run for the Rerun viewer in that file (``rerun FILE.rrd`` opens it), as
    ``dnmm run --save`` does; ``connect`` streams it live to a viewer: ``True`` as ``dnmm run``
    picks one (the viewer listening on Rerun's default port, else a new viewer window when
    ``rerun`` is on the PATH and a display exists, else the bundled web viewer on localhost,
    whose URL is printed and kept in ``run.viewer``), or a URL as ``--connect`` takes, refused
    where no viewer answers; ``log_every`` logs one tick in N to it (10, as the command line).
    Without either nothing is logged for a viewer.

    ``csv`` also writes the command line's CSV there. The GIL is released while the engines
    step (a Python policy takes it for its call). Ctrl-C stops the run at the next tick and
    raises ``KeyboardInterrupt``; a CSV asked for holds every tick up to there.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(scenario)
    if duration is not None:
        duration = float(duration)
    for name, policy in (("arm", arm), ("platform", platform)):
        if policy is not None and not callable(policy):
            raise TypeError(f"{name} = {policy!r}: must be a callable (observation dict -> two numbers)")
    if connect is True:
        connect = "default"
    elif connect is False:
        connect = None
    raw = _dnmm._run(
        scenario._inner,
        engine,
        duration,
        None if csv is None else os.fspath(csv),
        arm,
        platform,
        None if save is None else os.fspath(save),
        connect,
        int(log_every),
    )
    if raw.viewer_lost is not None:
        import warnings

        warnings.warn(
            f"the viewer went away during the run ({raw.viewer_lost}); the records are complete",
            stacklevel=2,
        )
    result = Run(raw)
    if result.viewer is not None:
        print(f"no native viewer here: open {result.viewer.url} in a browser (web viewer on localhost)")
    failure = raw.failure()
    if failure is not None:
        try:
            failure.run = result
        except AttributeError:  # pragma: no cover - exceptions without a __dict__
            pass
        raise failure
    if result.interrupted:
        raise KeyboardInterrupt(f"dnmm.run interrupted: {result!r}")
    return result


class Session:
    """A run you step yourself: each engine's closed loop waits at every control tick for your
    arm command (the platform follows its path under the scenario's law).

        session = dnmm.Session("bounded-orientation", engines="both")
        while session.running:
            obs = session.observe()            # {"ideal": {...}, "physical": {...}}
            session.step({e: my_law(o) for e, o in obs.items()})
        run = session.records()                # as dnmm.run returns it

    ``observe()`` gives each running engine's observation of the coming tick, the dict a
    Python law receives (see :func:`run`); ``step(command)`` hands each engine its ``(u1, u2)``
    (one pair for all, or a dict per engine) and advances one tick; the scenario's limits apply.
    An engine whose run ended (its duration, or the physical guard) drops out of
    ``observe()``; ``stopped`` says why (``None`` at the duration). ``records()`` ends what is
    still running and returns the records so far. ``run(arm=..., platform=...)`` runs callables
    instead, as :func:`run` does. Each engine steps in a thread of its own (the engines never
    interact, so stepping both is the lockstep of ``dnmm run --engine both``).
    """

    def __init__(self, scenario: Union[Scenario, str, None] = None, engines: str = "both") -> None:
        if engines not in ("ideal", "physical", "both"):
            raise ValueError(f'engines = {engines!r}: must be "ideal", "physical" or "both"')
        self.scenario = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
        self.engines = ["ideal", "physical"] if engines == "both" else [engines]
        self._steppers: dict[str, Any] = {}
        self._pending: dict[str, dict] = {}
        self.stopped: dict[str, Optional[str]] = {}
        self._raw: dict[str, Any] = {}
        for e in self.engines:
            self._steppers[e] = _dnmm.Stepper(self.scenario._inner, e)
            self._advance(e)

    def _advance(self, engine: str) -> None:
        obs, reason = self._steppers[engine].observe()
        if obs is None:
            self.stopped[engine] = reason
            self._raw[engine] = self._steppers.pop(engine).finish()
            self._pending.pop(engine, None)
        else:
            self._pending[engine] = obs

    @property
    def running(self) -> bool:
        """Whether an engine still waits for a command."""
        return bool(self._steppers)

    def observe(self) -> dict[str, dict]:
        """Each running engine's observation of the coming tick."""
        return {e: dict(o) for e, o in self._pending.items()}

    def step(self, command: Union[Tuple[float, float], Mapping[str, Tuple[float, float]]]) -> None:
        """Hands each running engine its arm command (rad/s) and advances it one tick."""
        for engine in list(self._steppers):
            u = command[engine] if isinstance(command, Mapping) else command
            u1, u2 = (float(x) for x in u)
            self._steppers[engine].act(u1, u2)
            self._advance(engine)

    def records(self) -> Run:
        """Ends every engine still running and returns the records up to here, with each
        engine's summary, as :func:`run` returns them."""
        for engine in list(self._steppers):
            self._raw[engine] = self._steppers.pop(engine).finish()
            self.stopped.setdefault(engine, None)
        self._pending.clear()
        merged = Run.__new__(Run)
        merged._records = {}
        merged.interrupted = False
        for engine in self.engines:
            if engine in self._raw:
                merged._records.update(Run(self._raw[engine])._records)
        return merged

    def run(self, arm: Optional[Policy] = None, platform: Optional[Policy] = None, **kwargs) -> Run:
        """Runs the session's scenario and engines with callables, as :func:`run` does."""
        engine = "both" if len(self.engines) == 2 else self.engines[0]
        return run(self.scenario, engine=engine, arm=arm, platform=platform, **kwargs)

    def close(self) -> None:
        """Ends every engine still running (its records are dropped unless read before)."""
        for s in self._steppers.values():
            s.close()
        self._steppers.clear()
        self._pending.clear()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
