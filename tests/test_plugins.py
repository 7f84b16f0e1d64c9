"""Plugins are found through the ``smmp`` entry-point group, built-ins included."""

import json
import os
import subprocess
import sys
from pathlib import Path

from .conftest import ROOT, run_cli
from .throwaway import install_plugin

THROWAWAY = '''
    from smmp.components import Component, Param
    from smmp.hookspecs import hookimpl

    @hookimpl
    def smmp_initialisers():
        return [Component("initialiser", "throwaway-init", dict,
                          (Param("scale", "float", 0.5, help="how much"),), summary="test only")]
'''


def test_throwaway_plugin_installed_via_entry_point_is_listed(tmp_path):
    env = dict(os.environ, **install_plugin(tmp_path, THROWAWAY))
    exe = Path(sys.executable).with_name("smmp")
    out = subprocess.run([str(exe), "plugins", "--json"], capture_output=True, text=True, env=env,
                         cwd=ROOT, timeout=300, check=True).stdout
    comps = {(c["kind"], c["name"]): c for c in json.loads(out)["components"]}
    mine = comps[("initialiser", "throwaway-init")]
    assert mine["plugin"] == "throwaway"
    assert mine["params"] == [{"name": "scale", "type": "float", "default": 0.5, "help": "how much",
                               "allowed": "a finite float"}]
    text = subprocess.run([str(exe), "plugins"], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=300, check=True).stdout
    assert "throwaway-init" in text and "scale (float) = 0.5" in text


def test_without_the_package_it_is_absent():
    status, out, _ = run_cli("plugins", "--json")
    assert status == 0
    names = {c["name"] for c in json.loads(out)["components"]}
    assert "throwaway-init" not in names
