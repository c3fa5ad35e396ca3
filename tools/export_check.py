"""Checks an `atari-dqn export` folder from Python, as a Hub user would use it.

    .venv/bin/python tools/export_check.py EXPORT_DIR

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt,
which has its pyyaml, torch and safetensors.)

Reads the card's YAML front matter with PyYAML (the Hub's fields: library_name, tags,
model-index with one mean_reward "mean +/- std" equal to eval.json's), then runs the card's
own PyTorch snippet in the folder (so its `load_state_dict(..., strict=True)` is the check)
and a greedy action on a blank stack. Prints one JSON line; exits 1 on any problem.
"""

import json
import os
import re
import sys

import yaml

PYYAML_VERSION = "6.0.3"


def main():
    if yaml.__version__ != PYYAML_VERSION:
        sys.exit(f"pyyaml {yaml.__version__} is installed; pip install pyyaml=={PYYAML_VERSION}")
    folder = sys.argv[1]
    problems = []
    card = open(os.path.join(folder, "README.md")).read()
    match = re.match(r"---\n(.*?)\n---\n", card, re.S)
    if not match:
        sys.exit("the card has no YAML front matter")
    meta = yaml.safe_load(match.group(1))
    scores = json.load(open(os.path.join(folder, "eval.json")))
    want = f"{scores['mean']:.2f} +/- {scores['std']:.2f}"
    if meta.get("library_name") != "atari-dqn":
        problems.append(f"library_name {meta.get('library_name')!r}")
    result = meta["model-index"][0]["results"][0]
    env_id = result["dataset"]["name"]
    for tag in ["deep-reinforcement-learning", "reinforcement-learning", env_id]:
        if tag not in meta.get("tags", []):
            problems.append(f"tag {tag} missing")
    metric = result["metrics"][0]
    if (metric["type"], metric["value"]) != ("mean_reward", want):
        problems.append(f"metric {metric}, want mean_reward {want!r}")
    for name in ["model.safetensors", "config.toml", "eval.json", "replay.mp4"]:
        if not os.path.isfile(os.path.join(folder, name)) or os.path.getsize(os.path.join(folder, name)) == 0:
            problems.append(f"{name} missing or empty")
    snippet = re.search(r"```python\n(.*?)```", card, re.S)
    action = None
    if snippet is None:
        problems.append("the card has no PyTorch snippet")
    else:
        scope = {}
        cwd = os.getcwd()
        os.chdir(folder)
        try:
            exec(snippet.group(1), scope)  # loads model.safetensors with strict=True
        finally:
            os.chdir(cwd)
        action = scope.get("action")
    print(json.dumps({"env_id": env_id, "mean_reward": metric["value"], "tags": meta["tags"],
                      "snippet_action": action, "problems": problems}))
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
