"""The Python package against the command line it wraps.

What a user relies on: the built-in scenarios load, a scenario written out as TOML loads back as
the same scenario, bad input raises ``dnmm.ScenarioError`` (a ``ValueError``) with the command
line's message (file, field, value, range), a run's arrays are the values of the CSV
``dnmm run --csv`` writes for the same scenario, bit for bit, the CSV a run writes is that file
byte for byte, the GIL is free while the engines step, and Ctrl-C stops a long run promptly
with its CSV kept up to there. ``DNMM_BIN`` names the command line binary (``tests/python.rs``
sets it).
"""

import csv
import io
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import dnmm

BIN = os.environ.get("DNMM_BIN", str(Path(__file__).resolve().parents[3] / "target/release/dnmm"))


def cli(*args):
    out = subprocess.run([BIN, *args], capture_output=True, text=True)
    return out


def test_the_built_in_scenarios_are_listed_and_load():
    names = dnmm.scenarios()
    assert names[0] == "paper-orientation"
    assert {"bounded-orientation", "bounded-no-orientation"} <= set(names)
    for name in names:
        s = dnmm.Scenario.load(name)
        assert s.name == f"<built-in {name}>"


def test_a_scenario_written_out_loads_back_as_the_same(tmp_path):
    s = dnmm.Scenario.load("bounded-orientation", set={"limits.u2_rad_s": 2.5, "arm.gear_ratios": [1.0, 2.0]})
    assert s["limits.u2_rad_s"] == 2.5
    assert s["arm.gear_ratios"] == [1.0, 2.0]
    path = tmp_path / "mine.toml"
    path.write_text(s.to_toml())
    back = dnmm.Scenario.load(path)
    assert back.to_dict() == s.to_dict()
    assert back.to_toml() == s.to_toml()
    with pytest.raises(KeyError, match="no field 'nope'"):
        s["limits.nope"]


@pytest.mark.parametrize(
    "set_, field",
    [
        ({"limits.u2_rad_s": -1.0}, "limits.u2_rad_s"),
        ({"arm.gear_ratios": [100.0, 2.0]}, "arm.gear_ratios[0]"),
        ({"simulation.no_such_field": 1}, "no_such_field"),
        ({"physical.solver.dt_s": 1e-300}, "physical.solver.dt_s"),
    ],
)
def test_bad_input_raises_scenario_error_with_the_command_line_s_message(set_, field):
    with pytest.raises(dnmm.ScenarioError) as caught:
        dnmm.Scenario.load("paper-orientation", set=set_)
    assert isinstance(caught.value, ValueError)
    message = str(caught.value)
    assert field in message and "<built-in paper-orientation>" in message, message
    # The command line refuses the same override with the same words.
    (key, value), = set_.items()
    toml_value = "[" + ", ".join(map(repr, value)) + "]" if isinstance(value, list) else repr(value)
    out = cli("check", "--set", f"{key}={toml_value}")
    assert out.returncode == 2
    assert message in out.stderr, (message, out.stderr)


def test_bad_arguments_name_themselves():
    s = dnmm.Scenario.load("bounded-orientation")
    with pytest.raises(ValueError, match='engine = "fast"'):
        dnmm.run(s, engine="fast")
    with pytest.raises(dnmm.ScenarioError, match="duration = -1"):
        dnmm.run(s, duration=-1)
    with pytest.raises(dnmm.ScenarioError, match="no-such-file.toml"):
        dnmm.Scenario.load("no-such-file.toml")
    with pytest.raises(dnmm.ScenarioError, match="not a scenario value"):
        dnmm.Scenario.load(set={"limits.u2_rad_s": object()})


def _cli_csv(path):
    """The CLI's CSV per engine: column -> array (an empty cell is NaN), as a user reads it."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    out = {}
    for engine in {r[0] for r in body}:
        mine = [r[1:] for r in body if r[0] == engine]
        out[engine] = {
            c: np.array([float(r[i]) if r[i] else math.nan for r in mine])
            for i, c in enumerate(header[1:])
        }
    return out


@pytest.mark.parametrize("scenario", ["bounded-orientation", "paper-no-orientation"])
def test_a_run_s_arrays_are_the_command_line_s_csv_bit_for_bit(tmp_path, scenario):
    cli_csv = tmp_path / "cli.csv"
    out = cli("run", "--headless", "--quiet", "--scenario", scenario, "--duration", "2", "--csv", str(cli_csv))
    assert out.returncode == 0, out.stderr
    py_csv = tmp_path / "py.csv"
    result = dnmm.run(scenario, engine="both", duration=2, csv=py_csv)
    assert py_csv.read_bytes() == cli_csv.read_bytes()
    expected = _cli_csv(cli_csv)
    assert set(result) == set(expected) == {"ideal", "physical"}
    for engine, columns in expected.items():
        records = result[engine]
        assert list(records) == list(columns)
        for c, values in columns.items():
            got = records[c]
            assert got.dtype == np.float64 and got.shape == values.shape
            # Bit for bit, NaN where the cell is empty.
            assert np.array_equal(got.view(np.uint64), values.view(np.uint64)), (engine, c)
    summary = result["physical"].summary
    for key in ["final_l_m", "final_l_m_arm", "converged", "arm_converged", "peak_u2_rad_s", "singular_passages"]:
        assert key in summary
    assert summary["end_s"] == pytest.approx(2.0)


def test_the_gil_is_released_while_the_engines_step():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    dnmm.run("bounded-orientation", engine="physical", duration=3)
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # A thread that held the GIL would leave the counter still for the whole run.
    assert len(during) > 0.3 * (end - start) / 0.001 * 0.1, (len(during), end - start)


def test_ctrl_c_stops_a_long_run_promptly_and_keeps_its_csv(tmp_path):
    path = tmp_path / "long.csv"
    script = textwrap.dedent(
        f"""
        import dnmm, sys
        print("started", flush=True)
        try:
            dnmm.run("bounded-orientation", engine="physical", duration=600, csv={str(path)!r})
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(3.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    waited = time.monotonic() - sent
    assert p.returncode == 130 and "interrupted" in out, (p.returncode, out)
    assert waited < 5.0, waited
    rows = path.read_text().splitlines()
    assert rows[0].startswith("engine,t,")
    # Every tick up to the interrupt, the last line complete.
    assert len(rows) > 100
    assert len(rows[-1].split(",")) == len(rows[0].split(","))


def test_records_convert_to_pandas():
    pd = pytest.importorskip("pandas")
    result = dnmm.run("bounded-orientation", engine="ideal", duration=0.5)
    frame = result["ideal"].to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == list(result["ideal"])
    assert len(frame) == result["ideal"].ticks == 501


def _paper_law_with_orientation(scenario):
    """Law (19) written in Python from the observation: u = K_l^{-1} (−Λ e) for e = (l_m, θ̃_m),
    as the built-in law computes it (the scenario's Λ, the controller's σ threshold aside)."""
    lam = np.array(scenario["arm.controller.lambda_per_s"])

    def law(obs):
        k = np.array(obs["k_l"])
        e = np.array([obs["l_m_arm"], obs["theta_m_err_rad"]])
        u = np.linalg.solve(k, -lam @ e)
        return float(u[0]), float(u[1])

    return law


def test_a_python_arm_law_drives_both_engines_as_the_built_in_one_does():
    s = dnmm.Scenario.load("paper-orientation", set={"simulation.duration_s": 3})
    built_in = dnmm.run(s, engine="both")
    mine = dnmm.run(s, engine="both", arm=_paper_law_with_orientation(s))
    for engine in ("ideal", "physical"):
        a, b = built_in[engine], mine[engine]
        assert a.ticks == b.ticks == 3001
        # The built-in law damps K_l only near a singularity, which this run never nears.
        assert np.max(np.abs(a["u1"] - b["u1"])) < 1e-6, engine
        assert np.max(np.abs(a["l_m"] - b["l_m"])) < 1e-6, engine


def test_an_exception_in_a_policy_stops_the_run_with_it_and_keeps_the_records():
    calls = []

    def law(obs):
        calls.append(obs)
        if len(calls) == 200:
            raise ZeroDivisionError("my law broke at tick 200")
        return 0.0, 0.0

    with pytest.raises(ZeroDivisionError, match="tick 200") as caught:
        dnmm.run("paper-orientation", engine="ideal", duration=5, arm=law)
    records = caught.value.run["ideal"]
    assert 150 <= records.ticks <= 202, records.ticks
    with pytest.raises(TypeError, match="two numbers"):
        dnmm.run("paper-orientation", engine="ideal", duration=1, arm=lambda obs: "fast")
    with pytest.raises(TypeError, match="must be a callable"):
        dnmm.run("paper-orientation", engine="ideal", duration=1, arm=3)


def test_the_limits_apply_after_a_python_policy():
    s = dnmm.Scenario.load("bounded-orientation", set={"simulation.duration_s": 0.5})
    r = dnmm.run(s, engine="ideal", arm=lambda obs: (100.0, -100.0), platform=lambda obs: (9.0, 9.0))
    ideal = r["ideal"]
    assert np.max(np.abs(ideal["u1"])) <= s["limits.u1_rad_s"] + 1e-12
    assert np.max(np.abs(ideal["u2"])) <= s["limits.u2_rad_s"] + 1e-12
    assert np.max(np.abs(ideal["v"])) <= s["limits.v_m_s"] + 1e-12


def test_the_gymnasium_environment_passes_the_checker_and_seeds_reproducibly():
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    import dnmm.gym  # noqa: F401  (registers the environment)

    for engine in ("ideal", "physical"):
        env = gym.make("dnmm/ArmPathFollowing-v0", engine=engine, duration_s=1.0)
        check_env(env.unwrapped, skip_render_check=True)
        a, _ = env.reset(seed=3)
        b, _ = env.reset(seed=3)
        c, _ = env.reset(seed=4)
        assert np.array_equal(a, b) and not np.array_equal(a, c), engine
        steps, total, done = 0, 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(np.zeros(2))
            assert env.observation_space.contains(obs)
            total += reward
            steps += 1
            done = terminated or truncated
        # 1 s of 1 ms ticks is 1001 ticks (t = 0 and t = 1 s both run), 10 per step: the 101st
        # step ends the episode, truncated; the rewards are never positive.
        assert truncated and not terminated and steps == 101, (engine, steps, info)
        assert total < 0.0
        env.close()



EXAMPLES = Path(__file__).resolve().parents[3] / "examples/python"


def test_the_example_script_runs_and_writes_its_figure(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "gap.png"
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "compare_engines.py"), str(out)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert out.stat().st_size > 10_000
    assert "law (19) in Python against the built-in law" in done.stdout


def test_the_example_notebook_executes():
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(EXAMPLES / "compare_engines.ipynb", as_version=4)
    # Outputs stay out of git: the notebook in the repository has none.
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    env_bin = str(Path(sys.executable).parent)
    os.environ["PATH"] = env_bin + os.pathsep + os.environ.get("PATH", "")
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3").execute()
    last = nb.cells[-1]["outputs"][0]["data"]["text/plain"]
    assert "array(" in last


def test_a_session_stepped_by_hand_is_the_run_a_python_law_gives():
    s = dnmm.Scenario.load("paper-orientation", set={"simulation.duration_s": 1})
    law = _paper_law_with_orientation(s)
    with dnmm.Session(s, engines="both") as session:
        ticks = 0
        while session.running:
            obs = session.observe()
            assert set(obs) <= {"ideal", "physical"}
            session.step({e: law(o) for e, o in obs.items()})
            ticks += 1
        stepped = session.records()
    assert ticks == 1001 and session.stopped == {"ideal": None, "physical": None}
    called = dnmm.run(s, engine="both", arm=law)
    for engine in ("ideal", "physical"):
        a, b = stepped[engine], called[engine]
        assert a.ticks == b.ticks == 1001
        # Each engine steps alone, so its records have its own columns; in a run of both the
        # CSV has the union, the other engine's diagnostics empty.
        assert set(a) <= set(b)
        for c in b:
            if c in a:
                assert np.array_equal(a[c], b[c], equal_nan=True), (engine, c)
            else:
                assert np.isnan(b[c]).all(), (engine, c)
        assert a.summary["final_l_m_arm"] == b.summary["final_l_m_arm"]


def test_a_session_s_records_stop_where_it_was_left():
    session = dnmm.Session("paper-orientation", engines="ideal")
    for _ in range(50):
        session.step((0.0, 0.0))
    run = session.records()
    assert 50 <= run["ideal"].ticks <= 51
    assert not session.running


def test_a_run_saves_a_recording_and_refuses_a_viewer_that_is_not_there(tmp_path):
    path = tmp_path / "run.rrd"
    dnmm.run("bounded-orientation", engine="both", duration=0.5, save=path)
    assert path.stat().st_size > 10_000
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(OSError, match="no Rerun viewer answers"):
        dnmm.run("bounded-orientation", duration=0.1, connect=f"rerun+http://127.0.0.1:{port}/proxy")
    with pytest.raises(ValueError, match="one destination"):
        dnmm.run("bounded-orientation", duration=0.1, save=path, connect=True)
    with pytest.raises(ValueError, match="log_every = 0"):
        dnmm.run("bounded-orientation", duration=0.1, save=path, log_every=0)


def test_connect_true_picks_a_viewer_as_the_command_line_does():
    import socket

    with socket.socket() as s:
        taken = s.connect_ex(("127.0.0.1", 9876)) == 0
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    script = "import dnmm; dnmm.run('bounded-orientation', engine='ideal', duration=0.1, connect=True)"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    if not taken:
        # Nothing to reach and no display: the bundled web viewer, its URL printed.
        assert "no native viewer here: open http://" in done.stdout, done.stdout


def test_a_web_viewer_serves_the_run_until_closed():
    import socket
    import urllib.request

    with socket.socket() as s:
        if s.connect_ex(("127.0.0.1", 9876)) == 0:
            pytest.fail("a viewer already listens on port 9876: this test needs it free")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    script = textwrap.dedent(
        """
        import dnmm, sys, urllib.request
        run = dnmm.run("bounded-orientation", engine="ideal", duration=0.2, connect=True)
        page = urllib.request.urlopen(run.viewer.url.split("?")[0], timeout=10).read()
        print("served", len(page), flush=True)
        run.viewer.close()
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "served" in done.stdout and "no native viewer here: open http://127.0.0.1:9090" in done.stdout, done.stdout
