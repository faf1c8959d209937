#!/usr/bin/env python3
"""The walls between the layers, checked from the includes and the link lines.

  core/ and app/ include no plugin header, no engine header and no torch header, and link no
  plugin target and no engine library;
  plugins/ include nothing of core/ or app/ (a plugin depends on sdk/ only);
  bench/ includes no .cpp file;
  inside core/, a room includes only itself and the rooms on the floors below it (CORE_FLOORS):
  the house drawn from its includes has no arrow back up a layer.

  layering_test.py SOURCE_DIR      check the tree; every break is printed as file:line
  layering_test.py --self-test     check that each rule catches a break planted in a scratch tree
"""
import os
import re
import sys
import tempfile

SOURCES = (".cpp", ".hpp", ".h", ".c", ".cc")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
# Engine, GL and torch headers: only plugins may see them.
ENGINE_HEADERS = re.compile(
    r"^(mujoco/|ode/|btBulletDynamicsCommon\.h|btBulletCollisionCommon\.h|BulletDynamics/|BulletCollision/|"
    r"LinearMath/|GL/|EGL/|GLFW/|torch/|ATen/|c10/)")
# Plugin targets (ours) and engine libraries, as CMake names them.
PLUGIN_TARGETS = re.compile(
    r"\b(dextrack_(physics|hand|learner|encoder|generator|robot|perception)\w*|dextrack_dynamixel|dextrack_ppo_core|"
    r"mujoco::mujoco|PkgConfig::(ODE|BULLET|OSMESA|EGL)|\$\{TORCH_LIBRARIES\}|torch)\b")
LINK = re.compile(r"target_link_libraries\s*\(([^)]*)\)", re.S)
# core/'s rooms, from the ground floor up. A room may include its own floor's and the floors below.
CORE_FLOORS = [
    ["common"],      # error, log, pose, atomic_file, progress
    ["host"],        # the plugin host
    ["config"],      # every config struct: a leaf of the domain
    ["scene"],       # the neutral scene, objects, the hand description
    ["task"],        # reward, residual action, metrics
    ["data"],        # files: references, demonstrations, checkpoints, object features
    ["adapters"],    # C++ over each plugin kind's vtable
    ["setup"],       # the experiment: config + plugins + scene, and its references
    ["references"],  # making references: generator, human sources, retargeting, perturbation
    ["env"],         # the batched tracking environment, controllers
    ["stages"],      # eval, sim2sim, simulate
    ["learning"],    # training, a checkpoint as a controller, object features
    ["trackers"],    # per-trajectory trackers: sampling, RL
    ["mining"],      # the tracking prior, mining, homotopy
    ["flywheel"],    # the data flywheel: stages 1..K
    ["deploy"],      # the real-hand loop
    ["report"],      # report.html, viewer.html
]
CORE_INCLUDE = re.compile(r"^core/([a-z_]+)/")


def files_under(root, top, suffixes):
    for base, _, names in os.walk(os.path.join(root, top)):
        for name in sorted(names):
            if name.endswith(suffixes):
                yield os.path.join(base, name)


def includes(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(1), m.group(2)


def plugin_private_headers(root):
    """Names of the headers that live under plugins/ (their own, private headers)."""
    names = set()
    for path in files_under(root, "plugins", (".hpp", ".h")):
        names.add(os.path.basename(path))
    return names


def check(root):
    breaks = []
    rel = lambda p: os.path.relpath(p, root)
    private = plugin_private_headers(root)
    for top in ("core", "app"):
        for path in files_under(root, top, SOURCES):
            for line, kind, header in includes(path):
                where = f"{rel(path)}:{line}: #include {header}"
                if header.startswith("plugins/"):
                    breaks.append(f"{where}: a plugin's header in {top}/")
                elif kind == '"' and "/" not in header and os.path.basename(header) in private \
                        and not os.path.exists(os.path.join(os.path.dirname(path), header)):
                    breaks.append(f"{where}: a plugin-private header in {top}/")
                elif ENGINE_HEADERS.match(header):
                    breaks.append(f"{where}: an engine, GL or torch header in {top}/ (only plugins may include it)")
        for path in files_under(root, top, ("CMakeLists.txt",)):
            with open(path, encoding="utf-8") as f:
                text = f.read()
            for m in LINK.finditer(text):
                for target in PLUGIN_TARGETS.finditer(m.group(1)):
                    line = text.count("\n", 0, m.start(1) + target.start()) + 1
                    breaks.append(f"{rel(path)}:{line}: links {target.group(0)}: {top}/ links no plugin and no engine")
    floor_of = {room: i for i, rooms in enumerate(CORE_FLOORS) for room in rooms}
    for path in files_under(root, "core", SOURCES):
        parts = os.path.relpath(path, os.path.join(root, "core")).split(os.sep)
        if len(parts) != 2:
            breaks.append(f"{rel(path)}: every core source lives in one room (core/<room>/<file>)")
            continue
        room = parts[0]
        if room not in floor_of:
            breaks.append(f"{rel(path)}: core/{room}/ is no room of CORE_FLOORS (tests/layering_test.py)")
            continue
        for line, _, header in includes(path):
            m = CORE_INCLUDE.match(header)
            if m and m.group(1) in floor_of and floor_of[m.group(1)] > floor_of[room]:
                breaks.append(f"{rel(path)}:{line}: #include {header}: core/{room}/ includes a room above it "
                              f"(core/{m.group(1)}/)")
            elif m and m.group(1) not in floor_of:
                breaks.append(f"{rel(path)}:{line}: #include {header}: no such room")
    for path in files_under(root, "plugins", SOURCES):
        for line, _, header in includes(path):
            if header.startswith(("core/", "app/")):
                breaks.append(f"{rel(path)}:{line}: #include {header}: a plugin depends on sdk/ only")
    for path in files_under(root, "bench", SOURCES):
        for line, _, header in includes(path):
            if header.endswith((".cpp", ".cc", ".c")):
                breaks.append(f"{rel(path)}:{line}: #include {header}: benches include headers, not sources")
    return breaks


def self_test():
    planted = {
        "core/common/a.cpp": '#include "plugins/robots/x/bus.hpp"\n',
        "core/common/b.cpp": '#include "bus.hpp"\n',
        "core/common/c.cpp": "#include <mujoco/mujoco.h>\n",
        "core/scene/up.cpp": '#include "core/config/config.hpp"\n#include "core/env/tracking_env.hpp"\n',
        "app/d.cpp": "#include <torch/torch.h>\n",
        "app/CMakeLists.txt": "target_link_libraries(dextrack PRIVATE dextrack_core\n  mujoco::mujoco)\n",
        "core/CMakeLists.txt": "target_link_libraries(dextrack_core PRIVATE dextrack_dynamixel)\n",
        "plugins/robots/x/bus.hpp": "#pragma once\n",
        "plugins/robots/x/p.cpp": '#include "core/log.hpp"\n#include "bus.hpp"\n',
        "bench/e.cpp": '#include "plugins/physics/ode/ode_plugin.cpp"\n',
        "core/env/fine.cpp": '#include "core/common/log.hpp"\n#include "core/env/controller.hpp"\n'
                             '#include <dextrack/dt_abi.h>\n#include <Eigen/Core>\n',
    }
    with tempfile.TemporaryDirectory() as root:
        for path, text in planted.items():
            os.makedirs(os.path.dirname(os.path.join(root, path)), exist_ok=True)
            with open(os.path.join(root, path), "w") as f:
                f.write(text)
        found = check(root)
    expected = ["core/common/a.cpp:1", "core/common/b.cpp:1", "core/common/c.cpp:1", "core/scene/up.cpp:2",
                "app/d.cpp:1", "app/CMakeLists.txt:2",
                "core/CMakeLists.txt:1", "plugins/robots/x/p.cpp:1", "bench/e.cpp:1"]
    missed = [e for e in expected if not any(b.startswith(e + ":") for b in found)]
    extra = [b for b in found if not any(b.startswith(e + ":") for e in expected)]
    for m in missed:
        print(f"self-test: the planted break at {m} was not caught")
    for e in extra:
        print(f"self-test: a false alarm: {e}")
    if missed or extra:
        return 1
    print(f"self-test: all {len(expected)} planted breaks caught, no false alarm")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    breaks = check(sys.argv[1])
    for b in breaks:
        print(b)
    if breaks:
        print(f"{len(breaks)} break(s) of the layering rules")
        return 1
    print("layering: core/ and app/ include and link no plugin and no engine; plugins include nothing of core/; "
          f"benches include no source; core/'s {len(CORE_FLOORS)} rooms include no room above them")
    return 0


if __name__ == "__main__":
    sys.exit(main())
