"""The configuration reference, generated from the config schema (``config``'s dataclasses and
their descriptions) and the defaults that Hydra composes from ``conf/``: every key, its
default (for a scene key, each scene's) and its description. The documentation site prints it
(``docs/hooks.py``); ``python -m sphflow.config_reference`` prints it too.
"""

from dataclasses import fields, is_dataclass

from omegaconf import OmegaConf

from .config import SCENE_SCHEMAS, Config, compose_config, doc_of, group_options, scene_names


def _flat(node, prefix=""):
    """{dotted key: value} of a nested config (lists stay whole: the gauges)."""
    out = {}
    for k, v in node.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def schema_keys(schema=Config, prefix=""):
    """[(dotted key, description)] of a schema dataclass, nested dataclasses expanded."""
    out = []
    for f in fields(schema):
        sub = f.default_factory() if callable(f.default_factory) else None
        if is_dataclass(sub):
            out += schema_keys(type(sub), f"{prefix}{f.name}.")
        else:
            out.append((f"{prefix}{f.name}", doc_of(schema, f.name)))
    return out


def defaults(scene=None):
    """The composed defaults (resolved), flat, for ``scene`` (None: the default scene)."""
    cfg = compose_config([] if scene is None else [f"scene={scene}"])
    return _flat(OmegaConf.to_container(cfg, resolve=True))


def shown(value):
    """A default as the command line would take it."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list):
        return "[" + ", ".join(_item(v) for v in value) + "]" if value else "[]"
    return str(value)


def _item(v):
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {shown(x)}" for k, x in v.items()) + "}"
    return shown(v)


def rows():
    """[(key, scenes, default, description)]: the run's keys (scenes ""), then every scene key
    with the scenes that have it ("all" or their names) and its default in each (one value
    where they agree: ``scene.deadrise`` ``wedge: 20.0; wedge_forced: 20.0; wedge_yettou:
    25.0``)."""
    base = defaults()
    out = []
    for key, doc in schema_keys():
        out.append((key, "", base["scene.name"] if key == "scene" else shown(base[key]), doc))
    by_key = {}
    for name in scene_names():
        flat = defaults(name)
        schema = SCENE_SCHEMAS[flat["scene._target_"]]
        for f in fields(schema):
            entry = by_key.setdefault(f"scene.{f.name}", {"doc": doc_of(schema, f.name),
                                                            "values": {}})
            entry["values"][name] = shown(flat[f"scene.{f.name}"])
    for key, entry in by_key.items():
        values = entry["values"]
        scenes = "all" if len(values) == len(scene_names()) else ", ".join(values)
        if len(set(values.values())) == 1:
            default = next(iter(values.values()))
        else:
            default = "; ".join(f"{scene}: {v}" for scene, v in values.items())
        out.append((key, scenes, default, entry["doc"]))
    return out


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown(table=None):
    """The reference as Markdown tables: groups, then keys (``table``: ``rows()``, made here
    when not given)."""
    lines = ["| group | options | chosen with |", "| --- | --- | --- |",
             f"| scene | {', '.join(scene_names())} | `scene=NAME` |",
             f"| solver | {', '.join(group_options('solver'))} | `solver=NAME` |",
             f"| experiment | {', '.join(group_options('experiment'))} | "
             "`+experiment=NAME` (a sweep) |",
             "| hydra/launcher | " + ", ".join(group_options("hydra/launcher")) +
             " (and Hydra's `basic`, `joblib`, `submitit_local`, `submitit_slurm`) | "
             "`hydra/launcher=NAME` |", "",
             "| key | default | description |", "| --- | --- | --- |"]
    table = rows() if table is None else table
    for key, scenes, default, doc in table:
        if not key.startswith("scene."):
            lines.append(f"| `{key}` | `{_cell(default)}` | {_cell(doc)} |")
    lines += ["", "Scene keys (`scene.KEY`; each scene's YAML in `conf/scene/` holds its values):",
              "", "| key | scenes | default | description |", "| --- | --- | --- | --- |"]
    for key, scenes, default, doc in table:
        if key.startswith("scene."):
            lines.append(f"| `{key}` | {scenes} | `{_cell(default)}` | {_cell(doc)} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown())
