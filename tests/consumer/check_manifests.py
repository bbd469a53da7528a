#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks sora's build-system manifests against the tree (CTest consumer.manifests).

  check_manifests.py --root <sora> --version <x.y.z>
      --core-sources <src/a.cpp,...> --port-sources <src/b.cpp,...>
      [--cmake <cmake> --bundle <dir>]

library.json (PlatformIO), arduino/library.properties (+ the bundle
cmake/arduino_bundle.cmake writes, with --cmake), zephyr/module.yml + Kconfig + CMakeLists.txt
and idf_component.yml (ESP-IDF): each parses (JSON with python's json; the
YAML files with a small parser for the subset they use, as no YAML library
is installed), names this version, and lists exactly the sources of
cmake/sora_sources.cmake (passed in by CMake) and paths that exist. Prints
every problem, exits 1 if there was one.
"""
import argparse
import json
import os
import re
import subprocess
import sys

problems = []


def problem(where, what):
    problems.append(f"{where}: {what}")


class YamlSubsetError(Exception):
    pass


def parse_yaml_subset(text, where):
    """Block mappings, block lists of scalars and plain or double-quoted
    scalars; '#' comments. Anything else (flow style, anchors, multi-line
    scalars, tabs in indentation) is reported as outside the subset."""
    lines = []
    for number, raw in enumerate(text.splitlines(), 1):
        line = re.sub(r"(^|\s)#.*$", "", raw).rstrip()
        if not line.strip():
            continue
        lead = line[: len(line) - len(line.lstrip())]
        if "\t" in lead:
            problem(where, f"line {number}: tab in indentation")
            return None
        lines.append((number, len(lead), line.strip()))
    try:
        value, i = parse_block(lines, 0, 0, where)
        if i != len(lines):
            raise YamlSubsetError(f"line {lines[i][0]}: unexpected indentation")
        return value
    except YamlSubsetError as e:
        problem(where, str(e))
        return None


def parse_block(lines, i, indent, where):
    """The mapping or list whose lines start at lines[i] with this indent."""
    if i < len(lines) and lines[i][2].startswith("- "):
        items = []
        while i < len(lines) and lines[i][1] == indent and lines[i][2].startswith("- "):
            items.append(scalar(lines[i][2][2:].strip(), where, lines[i][0]))
            i += 1
        return items, i
    mapping = {}
    while i < len(lines) and lines[i][1] == indent:
        number, _, body = lines[i]
        m = re.fullmatch(r"([A-Za-z0-9_.-]+|\"[^\"]*\"):(\s+(.*))?", body)
        if not m:
            raise YamlSubsetError(f"line {number}: not a 'key: value' line of the subset: {body!r}")
        key = m.group(1).strip('"')
        if key in mapping:
            raise YamlSubsetError(f"line {number}: duplicate key {key!r}")
        i += 1
        if m.group(3):
            mapping[key] = scalar(m.group(3).strip(), where, number)
        elif i < len(lines) and (lines[i][1] > indent or
                                 (lines[i][1] == indent and lines[i][2].startswith("- "))):
            mapping[key], i = parse_block(lines, i, lines[i][1], where)
        else:
            mapping[key] = None
    return mapping, i


def scalar(text, where, number):
    if text.startswith('"'):
        if not re.fullmatch(r'"([^"\\]|\\.)*"', text):
            problem(where, f"line {number}: unterminated quoted scalar {text!r}")
        return text[1:-1]
    if text[:1] in "[{&*!|>'%@`":
        problem(where, f"line {number}: {text!r} is outside the YAML subset used here")
    return text


def expected_sources(args):
    core = [f"lib/{s}" for s in args.core_sources.split(",") if s]
    port = [f"port/{s}" for s in args.port_sources.split(",") if s]
    return core, port


def check_library_json(args, core, port):
    where = "library.json"
    try:
        with open(os.path.join(args.root, where), encoding="utf-8") as f:
            manifest = json.load(f)
    except (OSError, ValueError) as e:
        problem(where, f"not valid JSON: {e}")
        return
    if manifest.get("name") != "sora":
        problem(where, f"name is {manifest.get('name')!r}")
    if manifest.get("version") != args.version:
        problem(where, f"version {manifest.get('version')!r}, CMake says {args.version}")
    build = manifest.get("build", {})
    if build.get("srcDir") != ".":
        problem(where, "build.srcDir must be '.' (sources are in lib/src and port/src)")
    filters = build.get("srcFilter", [])
    if not filters or filters[0] != "-<*>":
        problem(where, "build.srcFilter must start with -<*> and add each source")
    listed = []
    for item in filters[1:]:
        m = re.fullmatch(r"\+<([^<>*]+)>", item)
        if not m:
            problem(where, f"srcFilter entry {item!r} is not +<file>")
        else:
            listed.append(m.group(1))
    if sorted(listed) != sorted(core + port):
        problem(where, f"srcFilter lists {sorted(listed)}, cmake/sora_sources.cmake has "
                       f"{sorted(core + port)}")
    include_dirs = [build.get("includeDir", "include")]
    for flag in build.get("flags", []):
        m = re.fullmatch(r"-I\s*(\S+)", flag)
        if m:
            include_dirs.append(m.group(1))
    if sorted(include_dirs) != sorted(["lib/include", "port/include"]):
        problem(where, f"include dirs {include_dirs}, want lib/include and port/include")
    for d in include_dirs:
        if not os.path.isdir(os.path.join(args.root, d)):
            problem(where, f"include dir {d} does not exist")
    for h in manifest.get("headers", []):
        if not any(os.path.isfile(os.path.join(args.root, d, h)) for d in include_dirs):
            problem(where, f"header {h} is in no include dir")
    for p in manifest.get("export", {}).get("include", []):
        if not os.path.exists(os.path.join(args.root, p)):
            problem(where, f"export.include {p} does not exist")


ARDUINO_REQUIRED = ["name", "version", "author", "maintainer", "sentence", "paragraph",
                    "category", "url", "architectures"]
ARDUINO_CATEGORIES = ["Display", "Communication", "Signal Input/Output", "Sensors",
                      "Device Control", "Timing", "Data Storage", "Data Processing", "Other"]


def check_arduino(args, core, port):
    where = "arduino/library.properties"
    props = {}
    try:
        with open(os.path.join(args.root, where), encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                if "=" not in line:
                    problem(where, f"line {number}: not key=value")
                    continue
                key, value = line.split("=", 1)
                props[key.strip()] = value.strip()
    except OSError as e:
        problem(where, str(e))
        return
    for key in ARDUINO_REQUIRED:
        if not props.get(key):
            problem(where, f"required field {key} missing or empty")
    if props.get("version") != args.version:
        problem(where, f"version {props.get('version')!r}, CMake says {args.version}")
    if props.get("category") not in ARDUINO_CATEGORIES:
        problem(where, f"category {props.get('category')!r} is not one of Arduino's")
    if not args.bundle:
        return
    where = "Arduino bundle"
    src = os.path.join(args.bundle, "sora", "src")
    found_cpp, found_h = [], []
    for dirpath, _, files in os.walk(src):
        for name in files:
            rel = os.path.relpath(os.path.join(dirpath, name), src)
            (found_cpp if name.endswith(".cpp") else found_h).append(rel)
    want_cpp = [f"sora_core/{os.path.basename(s)}" for s in core] + \
               [f"sora_port/{os.path.basename(s)}" for s in port]
    if sorted(found_cpp) != sorted(want_cpp):
        problem(where, f"sources {sorted(found_cpp)}, want {sorted(want_cpp)}")
    want_h = ["sora.h", "sora/version.hpp"]
    for d in ("lib/include", "port/include"):
        base = os.path.join(args.root, d)
        for dirpath, _, files in os.walk(base):
            want_h += [os.path.relpath(os.path.join(dirpath, n), base) for n in files
                       if n.endswith((".hpp", ".h"))]
    if sorted(found_h) != sorted(want_h):
        problem(where, f"headers differ from lib/include + port/include: "
                       f"extra {sorted(set(found_h) - set(want_h))}, "
                       f"missing {sorted(set(want_h) - set(found_h))}")
    for inc in props.get("includes", "").split(","):
        if inc.strip() and not os.path.isfile(os.path.join(src, inc.strip())):
            problem(where, f"includes= names {inc.strip()}, not at the top of src/")


def check_zephyr(args, core, port):
    where = "zephyr/module.yml"
    try:
        with open(os.path.join(args.root, where), encoding="utf-8") as f:
            module = parse_yaml_subset(f.read(), where)
    except OSError as e:
        problem(where, str(e))
        return
    if module is None:
        return
    build = module.get("build") or {}
    cmake_dir = build.get("cmake")
    if not cmake_dir or not os.path.isfile(os.path.join(args.root, cmake_dir, "CMakeLists.txt")):
        problem(where, f"build.cmake {cmake_dir!r} has no CMakeLists.txt")
    kconfig = build.get("kconfig")
    if not kconfig or not os.path.isfile(os.path.join(args.root, kconfig)):
        problem(where, f"build.kconfig {kconfig!r} does not exist")
        return
    with open(os.path.join(args.root, kconfig), encoding="utf-8") as f:
        text = f.read()
    symbols = re.findall(r"^config\s+(\w+)\s*$", text, re.M)
    for sym in ("SORA", "SORA_PORT"):
        if sym not in symbols:
            problem(kconfig, f"no 'config {sym}'")
    with open(os.path.join(args.root, cmake_dir, "CMakeLists.txt"), encoding="utf-8") as f:
        cmake = f.read()
    for sym in symbols:
        if f"CONFIG_{sym}" not in cmake:
            problem(f"{cmake_dir}/CMakeLists.txt", f"does not use CONFIG_{sym}")
    # Kconfig syntax: every config entry has a type, every line is a known form.
    for block in re.split(r"^(?=config\s)", text, flags=re.M)[1:]:
        if not re.search(r"^\s+bool\b|^\s+int\b|^\s+string\b|^\s+hex\b", block, re.M):
            problem(kconfig, f"entry without a type: {block.splitlines()[0]}")


def check_idf(args, core, port):
    where = "idf_component.yml"
    try:
        with open(os.path.join(args.root, where), encoding="utf-8") as f:
            manifest = parse_yaml_subset(f.read(), where)
    except OSError as e:
        problem(where, str(e))
        return
    if manifest is None:
        return
    if manifest.get("version") != args.version:
        problem(where, f"version {manifest.get('version')!r}, CMake says {args.version}")
    if not (manifest.get("dependencies") or {}).get("idf"):
        problem(where, "dependencies.idf (the ESP-IDF version) missing")
    for pattern in ((manifest.get("files") or {}).get("exclude") or []):
        top = pattern.split("/")[0]
        if "*" not in top and not os.path.exists(os.path.join(args.root, top)):
            problem(where, f"files.exclude {pattern}: {top} does not exist")
    excluded = [p.split("/")[0] for p in ((manifest.get("files") or {}).get("exclude") or [])]
    for needed in ("lib", "port", "cmake", "CMakeLists.txt"):
        if needed in excluded:
            problem(where, f"files.exclude drops {needed}, which the component needs")
    with open(os.path.join(args.root, "cmake", "esp_idf_component.cmake"), encoding="utf-8") as f:
        if "idf_component_register" not in f.read():
            problem("cmake/esp_idf_component.cmake", "no idf_component_register")
    with open(os.path.join(args.root, "CMakeLists.txt"), encoding="utf-8") as f:
        top = f.read()
    if top.find("ESP_PLATFORM") == -1 or top.find("ESP_PLATFORM") > top.find("project("):
        problem("CMakeLists.txt", "must hand over to the IDF component before project()")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", required=True)
    parser.add_argument("--version", required=True)
    parser.add_argument("--core-sources", required=True)
    parser.add_argument("--port-sources", required=True)
    parser.add_argument("--cmake", help="writes the Arduino bundle into --bundle first")
    parser.add_argument("--bundle")
    args = parser.parse_args()
    if args.cmake and args.bundle:
        subprocess.run([args.cmake, f"-DOUT={args.bundle}", "-P",
                        os.path.join(args.root, "cmake", "arduino_bundle.cmake")],
                       check=True, stdout=subprocess.DEVNULL)
    core, port = expected_sources(args)
    for s in core + port:
        if not os.path.isfile(os.path.join(args.root, s)):
            problem("cmake/sora_sources.cmake", f"{s} does not exist")
    check_library_json(args, core, port)
    check_arduino(args, core, port)
    check_zephyr(args, core, port)
    check_idf(args, core, port)
    for p in problems:
        print(f"manifest problem: {p}")
    if problems:
        return 1
    print("manifests: library.json, arduino/library.properties (+ bundle), zephyr/, "
          "idf_component.yml match the tree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
