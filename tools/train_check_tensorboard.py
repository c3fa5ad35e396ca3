"""Checks that TensorBoard reads a training run's event file and that it agrees with the run.

    .venv/bin/python tools/train_check_tensorboard.py RUN_DIR

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt,
which has tensorboard 2.20.0.)

Loads the run's `events.out.tfevents.*` with TensorBoard's own EventAccumulator (the loader
behind its web UI), then compares every scalar with the matching metrics.csv row: same step,
same value (as float32). Then the run's configuration, read back two ways:

- with EventAccumulator and the hparams plugin's parsers (`metadata.parse_*_plugin_data`):
  the `config/text_summary` text must be a TOML block whose content is config.toml byte for
  byte (its last one: a resume that changed keys adds one at its step), and the experiment's
  hparam infos (name and type) and the session start's values the keys and values of the
  run's first config text, which is config.toml's unless the run was extended (TensorBoard
  keeps a run's first HParams): numbers as numbers, strings and booleans as such;
- through the hparams plugin's own HTTP routes (`/experiment`, `/session_groups`, what the
  HParams tab shows): the same hparams, and for a finished run the status STATUS_SUCCESS and
  the metrics `hparams/mean_return` (mean of the last 100 games of metrics.csv) and
  `hparams/best_mean_return` (best.json's score) at the last step.

Prints a JSON summary; exits 1 on any mismatch.
"""

import csv
import glob
import json
import os
import struct
import sys
import tomllib

import tensorboard
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

# The version these checks were written against and run with (its protos and routes).
TENSORBOARD_VERSION = "2.20.0"


def f32(x):
    return struct.unpack("<f", struct.pack("<f", float(x)))[0]


def main():
    if tensorboard.__version__ != TENSORBOARD_VERSION:
        sys.exit(f"tensorboard {tensorboard.__version__} is installed; these checks need "
                 f"{TENSORBOARD_VERSION}: pip install tensorboard=={TENSORBOARD_VERSION}")
    run = sys.argv[1]
    files = glob.glob(os.path.join(run, "events.out.tfevents.*"))
    if len(files) != 1:
        sys.exit(f"expected one event file in {run}, found {files}")
    acc = EventAccumulator(files[0], size_guidance={"scalars": 0, "tensors": 0})
    acc.Reload()
    tags = acc.Tags()["scalars"]
    want = {
        "game": [("charts/episodic_return", "return"), ("charts/episodic_length", "length"), ("charts/epsilon", "epsilon")],
        "train": [("losses/td_loss", "loss"), ("losses/q_values", "mean_q"), ("charts/SPS", "steps_per_s")],
    }
    expected = {tag: [] for rows in want.values() for tag, _ in rows}
    with open(os.path.join(run, "metrics.csv")) as f:
        for row in csv.DictReader(f):
            for tag, column in want[row["kind"]]:
                expected[tag].append((int(row["step"]), f32(row[column])))
    problems = []
    counts = {}
    for tag, rows in expected.items():
        got = [(e.step, e.value) for e in acc.Scalars(tag)] if tag in tags else []
        counts[tag] = len(got)
        if len(got) != len(rows):
            problems.append(f"{tag}: {len(got)} events, {len(rows)} CSV rows")
            continue
        for (gs, gv), (ws, wv) in zip(got, rows):
            # steps/s is rounded to 0.1 in the CSV; everything else must be equal.
            tol = 0.051 if tag == "charts/SPS" else 0.0
            if gs != ws or abs(gv - wv) > tol:
                problems.append(f"{tag}: event ({gs}, {gv}) vs CSV ({ws}, {wv})")
                break
    config_text = open(os.path.join(run, "config.toml")).read()
    config = tomllib.loads(config_text)
    games = [row for row in csv.DictReader(open(os.path.join(run, "metrics.csv"))) if row["kind"] == "game"]
    started, texts = check_config_texts(acc, config_text, problems)
    hparams = check_hparams(acc, started, problems)
    plugin = check_hparams_plugin(run, started, games, problems)
    hparams["config_texts"] = texts
    print(json.dumps({"event_file": os.path.basename(files[0]), "tags": sorted(tags), "events": counts,
                      "hparams": hparams, "hparams_plugin": plugin, "problems": problems}))
    sys.exit(1 if problems else 0)


def kind_of(value):
    """A config.toml value as the hparams plugin's DataType and google.protobuf.Value member."""
    if isinstance(value, bool):
        return "DATA_TYPE_BOOL", "bool_value", value
    if isinstance(value, (int, float)):
        return "DATA_TYPE_FLOAT64", "number_value", float(value)
    return "DATA_TYPE_STRING", "string_value", str(value)


def check_config_texts(acc, config_text, problems):
    """The config texts: the last must be config.toml's; returns the first's config and the count."""
    from tensorboard.util import tensor_util

    tag = "config/text_summary"
    events = acc.Tensors(tag) if tag in acc.Tags()["tensors"] else []
    texts = [tensor_util.make_ndarray(e.tensor_proto).item().decode() for e in events]
    want = "```toml\n" + config_text.rstrip("\n") + "\n```"
    if not texts or texts[-1] != want:
        problems.append(f"config text {texts[-1:]!r} is not config.toml's block")
    if not texts or not texts[0].startswith("```toml\n") or not texts[0].endswith("\n```"):
        problems.append("the first config text is not a TOML block")
        return tomllib.loads(config_text), len(texts)
    return tomllib.loads(texts[0][len("```toml\n"):-len("\n```")]), len(texts)


def check_hparams(acc, config, problems):
    """The HParams summaries, through EventAccumulator and the plugin's parsers, against `config`."""
    from tensorboard.plugins.hparams import api_pb2, metadata

    content = acc.PluginTagToContent(metadata.PLUGIN_NAME)
    if metadata.EXPERIMENT_TAG not in content or metadata.SESSION_START_INFO_TAG not in content:
        problems.append(f"no HParams experiment/session start: {sorted(content)}")
        return {}
    experiment = metadata.parse_experiment_plugin_data(content[metadata.EXPERIMENT_TAG])
    start = metadata.parse_session_start_info_plugin_data(content[metadata.SESSION_START_INFO_TAG])
    infos = {i.name: api_pb2.DataType.Name(i.type) for i in experiment.hparam_infos}
    if set(infos) != set(config) or set(start.hparams) != set(config):
        problems.append(f"hparams keys {sorted(start.hparams)} / infos {sorted(infos)} vs config.toml {sorted(config)}")
    for key, value in config.items():
        data_type, member, want = kind_of(value)
        if infos.get(key) != data_type:
            problems.append(f"hparam info {key}: {infos.get(key)}, want {data_type}")
        got = start.hparams.get(key)
        if got is None or got.WhichOneof("kind") != member or getattr(got, member) != want:
            problems.append(f"hparam {key}: {got}, want {member} {want!r}")
    metrics = [m.name.tag for m in experiment.metric_infos]
    if metrics != ["hparams/mean_return", "hparams/best_mean_return"]:
        problems.append(f"experiment metrics {metrics}")
    ended = metadata.SESSION_END_INFO_TAG in content
    status = None
    if ended:
        end = metadata.parse_session_end_info_plugin_data(content[metadata.SESSION_END_INFO_TAG])
        status = api_pb2.Status.Name(end.status)
    return {"keys": len(start.hparams), "metrics": metrics, "session_end": status}


def check_hparams_plugin(run, config, games, problems):
    """What the HParams tab shows: the plugin's /experiment and /session_groups routes."""
    from werkzeug import test as wtest, wrappers
    from tensorboard.backend.event_processing import data_provider, plugin_event_multiplexer
    from tensorboard.plugins import base_plugin
    from tensorboard.plugins.hparams import hparams_plugin

    mux = plugin_event_multiplexer.EventMultiplexer()
    mux.AddRunsFromDirectory(run)
    mux.Reload()
    provider = data_provider.MultiplexerDataProvider(mux, run)
    plugin = hparams_plugin.HParamsPlugin(base_plugin.TBContext(logdir=run, multiplexer=mux, data_provider=provider))
    apps = plugin.get_plugin_apps()

    def post(route, body):
        response = wtest.Client(apps[route], wrappers.Response).post(
            route, data=json.dumps(body), content_type="application/json")
        if response.status_code != 200:
            problems.append(f"{route}: HTTP {response.status_code} {response.get_data(as_text=True)[:200]}")
            return {}
        return json.loads(response.get_data(as_text=True))

    experiment = post("/experiment", {"experimentName": ""})
    names = sorted(i["name"] for i in experiment.get("hparamInfos", []))
    if names != sorted(config):
        problems.append(f"/experiment hparams {names} vs config.toml {sorted(config)}")
    statuses = ["STATUS_UNKNOWN", "STATUS_SUCCESS", "STATUS_FAILURE", "STATUS_RUNNING"]
    groups = post("/session_groups", {"experimentName": "", "allowedStatuses": statuses,
                                      "colParams": [], "startIndex": 0, "sliceSize": 10})
    groups = groups.get("sessionGroups", [])
    if len(groups) != 1 or len(groups[0]["sessions"]) != 1:
        problems.append(f"/session_groups: {len(groups)} groups, want one session")
        return {}
    shown = groups[0]["hparams"]
    for key, value in config.items():
        want = kind_of(value)[2]
        if shown.get(key) != want:
            problems.append(f"/session_groups hparam {key}: {shown.get(key)!r}, want {want!r}")
    session = groups[0]["sessions"][0]
    metrics = {m["name"]["tag"]: m for m in session["metricValues"]}
    out = {"status": session["status"], "metrics": {t: m["value"] for t, m in metrics.items()}}
    if session["status"] != "STATUS_SUCCESS":
        problems.append(f"session status {session['status']}: the run did not finish")
        return out
    last_step = int(config["total_steps"])  # the run's first: it went at least that far
    returns = [float(g["return"]) for g in games][-100:]
    want = {"hparams/mean_return": f32(sum(returns) / len(returns)) if returns else None}
    best = os.path.join(run, "best.json")
    want["hparams/best_mean_return"] = f32(json.load(open(best))["score"]) if os.path.exists(best) else None
    for tag, value in want.items():
        got = metrics.get(tag)
        if value is None:
            if got is not None:
                problems.append(f"{tag}: {got['value']} without games")
        elif got is None or f32(got["value"]) != value or got["trainingStep"] < last_step:
            problems.append(f"{tag}: {got}, want {value} at step {last_step} or later")
    return out


if __name__ == "__main__":
    main()
