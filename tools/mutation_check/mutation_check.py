#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Mutation check for the datasheet constants (issue 17).

Applies one small edit at a time to a driver or chip-model source (a
sensitivity or an output-data period changed by 0.1 %, an identity value
changed by one), rebuilds the chip tests, runs them, and reports "killed"
(some test failed) or "survived" (every test still passed: the constant is
not pinned). Every edit is reverted before the next one, also when the
script is interrupted; a file that is already modified in git is refused,
so the check never mixes with work in progress.

Not run by CI (each mutation rebuilds what includes the edited file: about
a minute per mutation on two cores). Usage, from the repository root:

    cmake -S . -B build -DSORA_SANITIZER_TESTS=OFF
    tools/mutation_check/mutation_check.py --build build [--filter 'ChipSuite*'] [--only NAME]...

Exit status: 0 when every mutation was killed, 1 when one survived, 2 on a
usage, build or setup error.
"""

import argparse
import pathlib
import subprocess
import sys

# (name, file, exact text, replacement). The text must occur exactly once.
MUTATIONS = [
    # The four of issue 17 that used to survive.
    ("L3GD20H 2000 dps 70 -> 70.1 mdps/LSB", "port/include/sora/port/drivers/l3gd20h.hpp",
     "case L3gd20hFullScale::dps2000: return {1000, 70};",
     "case L3gd20hFullScale::dps2000: return {10000, 701};"),
    ("LSM6DSO 2000 dps 70 -> 70.1 mdps/LSB", "port/include/sora/port/drivers/lsm6dso.hpp",
     "case Lsm6dsoFullScale::dps2000: return {1000, 70};",
     "case Lsm6dsoFullScale::dps2000: return {10000, 701};"),
    ("BMI088 1000 dps 32.768 -> 32.8 LSB/dps", "port/include/sora/port/drivers/bmi088_gyro.hpp",
     "case Bmi088GyroRange::dps1000: return {32768, 1000};",
     "case Bmi088GyroRange::dps1000: return {32800, 1000};"),
    ("MPU-6xxx 1000 dps 32.8 -> 32.9 LSB/dps", "port/include/sora/port/drivers/mpu6xxx.hpp",
     "case Mpu6xxxFullScale::dps1000: return {328, 10};",
     "case Mpu6xxxFullScale::dps1000: return {329, 10};"),
    ("ICM-42688-P 2000 dps 16.4 -> 16.4164 LSB/dps", "port/include/sora/port/drivers/icm42688.hpp",
     "case Icm42688FullScale::dps2000: return {164, 10};",
     "case Icm42688FullScale::dps2000: return {164164, 10000};"),
    # One ODR period per chip, +0.1 %.
    ("ICM-42688-P 200 Hz period +0.1 %", "port/include/sora/port/drivers/icm42688.hpp",
     "case Icm42688Odr::hz200: return period_ns_from_mhz(200000);",
     "case Icm42688Odr::hz200: return period_ns_from_mhz(199800);"),
    ("LSM6DSO 52 Hz period +0.1 %", "port/include/sora/port/drivers/lsm6dso.hpp",
     "case Lsm6dsoOdr::hz52: return period_ns_from_mhz(52000);",
     "case Lsm6dsoOdr::hz52: return period_ns_from_mhz(51948);"),
    ("BMI088 400 Hz period +0.1 %", "port/include/sora/port/drivers/bmi088_gyro.hpp",
     "case Bmi088GyroBandwidth::odr400_bw47: return period_ns_from_mhz(400000);",
     "case Bmi088GyroBandwidth::odr400_bw47: return period_ns_from_mhz(399600);"),
    ("MPU-6500 8 kHz period +0.1 %", "port/include/sora/port/drivers/mpu6xxx.hpp",
     "if (dlpf_off && v == Mpu6xxxVariant::mpu6500) return 125000u;",
     "if (dlpf_off && v == Mpu6xxxVariant::mpu6500) return 125125u;"),
    ("MPU-6xxx 1 kHz period +0.1 %", "port/include/sora/port/drivers/mpu6xxx.hpp",
     "return (dlpf_off ? 125000u : 1000000u) * (1u + c.smplrt_div);",
     "return (dlpf_off ? 125000u : 1001000u) * (1u + c.smplrt_div);"),
    ("L3GD20H 100 Hz period +0.1 %", "port/include/sora/port/drivers/l3gd20h.hpp",
     "case L3gd20hOdr::hz100: return period_ns_from_mhz(100000);",
     "case L3gd20hOdr::hz100: return period_ns_from_mhz(99900);"),
    # One identity value per chip.
    ("ICM-42688-P WHO_AM_I 0x47 -> 0x46", "port/include/sora/port/drivers/icm42688.hpp",
     "who_am_i_value = 0x47;", "who_am_i_value = 0x46;"),
    ("LSM6DSO WHO_AM_I 0x6C -> 0x6D", "port/include/sora/port/drivers/lsm6dso.hpp",
     "who_am_i_value = 0x6C;", "who_am_i_value = 0x6D;"),
    ("BMI088 GYRO_CHIP_ID 0x0F -> 0x0E", "port/include/sora/port/drivers/bmi088_gyro.hpp",
     "chip_id_value = 0x0F;", "chip_id_value = 0x0E;"),
    ("MPU-6500 WHO_AM_I 0x70 -> 0x71", "port/include/sora/port/drivers/mpu6xxx.hpp",
     "std::uint8_t{0x68} : std::uint8_t{0x70}", "std::uint8_t{0x68} : std::uint8_t{0x71}"),
    ("MPU-6050 WHO_AM_I 0x68 -> 0x69", "port/include/sora/port/drivers/mpu6xxx.hpp",
     "std::uint8_t{0x68} : std::uint8_t{0x70}", "std::uint8_t{0x69} : std::uint8_t{0x70}"),
    ("L3GD20H WHO_AM_I 0xD7 -> 0xD6", "port/include/sora/port/drivers/l3gd20h.hpp",
     "who_am_i_value = 0xD7;", "who_am_i_value = 0xD6;"),
    # The chip models are datasheet models too: the same 0.1 % there.
    ("model ICM-42688-P 2000 dps 16.4 -> 16.4164", "host_sim/src/chip_icm42688.cpp",
     "kSensitivityLsbPerDps[8] = {16.4, 32.8,", "kSensitivityLsbPerDps[8] = {16.4164, 32.8,"),
    ("model ICM-42688-P 1 kHz period +0.1 %", "host_sim/src/chip_icm42688.cpp",
     "250000,   500000,   1000000,  5000000,", "250000,   500000,   1001000,  5000000,"),
    ("model LSM6DSO 2000 dps 70 -> 70.07 mdps/LSB", "host_sim/src/chip_lsm6dso.cpp",
     "default: return 70.0;", "default: return 70.07;"),
    ("model BMI088 1000 dps 32.768 -> 32.8008", "host_sim/src/chip_bmi088_gyro.cpp",
     "return 32768.0 / 1000.0;", "return 32800.768 / 1000.0;"),
    ("model MPU-6xxx 2000 dps 16.4 -> 16.4164", "host_sim/src/chip_mpu6xxx.cpp",
     "return 16.4;", "return 16.4164;"),
    ("model L3GD20H 2000 dps 70 -> 70.07 mdps/digit", "host_sim/src/chip_l3gd20h.cpp",
     "return 1000.0 / 70.0;", "return 1000.0 / 70.07;"),
]


def run(cmd, cwd):
    return subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, help="a configured CMake build directory")
    ap.add_argument("--target", default="chip_tests")
    ap.add_argument("--filter", default="*", help="--gtest_filter for the test binary")
    ap.add_argument("--only", action="append", default=None,
                    help="run only mutations whose name contains this (repeatable)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the check that the unmutated tree passes (when known)")
    ap.add_argument("-j", default="2", help="build jobs")
    args = ap.parse_args()

    root = pathlib.Path(__file__).resolve().parents[2]
    build = pathlib.Path(args.build).resolve()
    binary = build / "tests" / args.target
    chosen = [m for m in MUTATIONS if args.only is None or any(o in m[0] for o in args.only)]
    if not chosen:
        print("no mutation matches --only", file=sys.stderr)
        return 2

    files = sorted({m[1] for m in chosen})
    dirty = run(["git", "status", "--porcelain", "--"] + files, root).stdout.strip()
    if dirty:
        print("refusing: these files have uncommitted changes:\n" + dirty, file=sys.stderr)
        return 2
    for name, path, old, _ in chosen:
        count = (root / path).read_text().count(old)
        if count != 1:
            print(f"{name}: the text occurs {count} times in {path}", file=sys.stderr)
            return 2

    def build_and_test():
        b = run(["cmake", "--build", str(build), "-j", args.j, "--target", args.target], root)
        if b.returncode != 0:
            return "build-error", b.stdout[-2000:]
        t = run([str(binary), f"--gtest_filter={args.filter}", "--gtest_brief=1"], root)
        failed = []
        for line in t.stdout.splitlines():
            if not line.startswith("[  FAILED  ]") or "listed below" in line:
                continue
            test = line.split("]", 1)[1].strip().split(",")[0].split(" (")[0]
            if test and test[0].isalpha() and test not in failed:
                failed.append(test)
        return ("killed" if t.returncode != 0 else "survived"), failed

    if not args.no_baseline:
        print("baseline (no mutation) ...", flush=True)
        verdict, detail = build_and_test()
        if verdict != "survived":
            print(f"the unmutated tree does not pass ({verdict}):\n{detail}", file=sys.stderr)
            return 2

    results = []
    for name, path, old, new in chosen:
        f = root / path
        original = f.read_text()
        try:
            f.write_text(original.replace(old, new, 1))
            verdict, detail = build_and_test()
        finally:
            f.write_text(original)
        failed = len(detail) if verdict == "killed" else 0
        example = detail[0] if verdict == "killed" and detail else ""
        results.append((name, verdict, failed, example))
        print(f"{verdict:9} {name}  ({failed} failed{': ' + example if example else ''})",
              flush=True)
    # Leave the build matching the tree again.
    run(["cmake", "--build", str(build), "-j", args.j, "--target", args.target], root)

    print("\n| mutation | result | failing tests | e.g. |\n|---|---|---|---|")
    for name, verdict, failed, example in results:
        print(f"| {name} | {verdict} | {failed} | {example} |")
    if any(v == "build-error" for _, v, _, _ in results):
        return 2
    return 1 if any(v == "survived" for _, v, _, _ in results) else 0


if __name__ == "__main__":
    sys.exit(main())
