"""The configuration reference is generated from the schema: every key has a description, and
it lists every key that ``sphflow --help`` lists, with the same default, for every scene."""

import subprocess
import sys

import pytest
import yaml

from sphflow.config import SCENE_SCHEMAS, scene_names
from sphflow.config_reference import _flat, markdown, rows, schema_keys, shown


def test_every_key_of_the_schema_has_a_description():
    keys = schema_keys() + [(f"scene.{k}", d) for schema in SCENE_SCHEMAS.values()
                            for k, d in schema_keys(schema)]
    missing = [k for k, d in keys if not d.strip()]
    assert not missing, f"keys without a description: {missing}"
    assert len(keys) > 50


def _help_defaults(scene):
    out = subprocess.run([sys.executable, "-m", "sphflow", f"scene={scene}", "--help"],
                         capture_output=True, text=True, check=True).stdout
    block = out.split("== Config (the defaults) ==", 1)[1].split("\n", 2)[2]
    block = block.split("\nNamed sweeps", 1)[0]
    return _flat(yaml.safe_load(block))


@pytest.fixture(scope="module")
def reference():
    """(rows, the Markdown made of them), composed once for the module."""
    table = rows()
    return table, markdown(table)


@pytest.mark.parametrize("scene", scene_names())
def test_the_reference_lists_every_key_of_sphflow_help_with_its_default(scene, reference):
    table, text = reference
    listed = {key: default for key, _, default, _ in table}
    for key, value in _help_defaults(scene).items():
        assert key in listed, f"{key} (in sphflow --help) is not in the reference"
        assert f"`{key}`" in text
        default = listed[key]
        want = shown(value)
        if key == "scene":
            continue  # the group: the reference names its options
        assert default == want or f"{scene}: {want}" in default.split("; "), (key, default, want)
