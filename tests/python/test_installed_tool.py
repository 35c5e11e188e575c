"""The installed tool: the release binary copied alone into an empty directory, with no cargo on
PATH, HOME elsewhere and no source tree in reach of its working directory, packages, synthesises
into a bundle and tunes FMUs — byte for byte what the same commands give in the source tree.

The FMU binaries and their describe binaries are built into `faultpid` (build.rs), so nothing
here may fall back to cargo: a fallback would fail for want of cargo, not silently succeed."""

import os
import pathlib
import shutil
import subprocess
import zipfile

from conftest import ROOT

# Commands as a user runs them, relative to the working directory (so that every path a file
# records, e.g. `origin` in tuning.json, is the same string in both runs).
COMMANDS = [
    ["fmu", "build", "--out", "fmus"],
    ["fmu", "build", "--config", "ur5like.toml", "--out", "fmus-ur5like"],
    ["synthesize", "--case", "paper", "--no-plots", "--out", "synthesis", "--fmu-out", "bundle"],
    ["fmu", "tune", "--gains", "synthesis/result.json", "fmus/faultpid_pid.fmu", "--out", "tuned_pid.fmu"],
]
# Output directories and files compared byte for byte (the synthesis' own result files carry
# wall-clock timings; their gains reach the bundle and the tuned FMU, which are compared).
COMPARED = ["fmus", "fmus-ur5like", "bundle", "tuned_pid.fmu"]
INPUTS = ["ur5like.toml", "ur5like.urdf"]


def files_of(root: pathlib.Path):
    """Every output file compared, relative path → bytes."""
    out = {}
    for name in COMPARED:
        path = root / name
        paths = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
        for p in paths:
            out[str(p.relative_to(root))] = p.read_bytes()
    return out


def run_all(binary, cwd: pathlib.Path, env):
    for name in INPUTS:
        shutil.copy(ROOT / "examples" / name, cwd / name)
    for args in COMMANDS:
        done = subprocess.run([str(binary), *args], cwd=cwd, env=env, capture_output=True, text=True)
        assert done.returncode == 0, f"faultpid {' '.join(args)} in {cwd}:\n{done.stderr}"


def bare_environment(home: pathlib.Path):
    """PATH with only the system directories (no cargo, no rustup), HOME elsewhere, and none of
    cargo's or rustup's variables."""
    path = os.pathsep.join(d for d in ["/usr/local/bin", "/usr/bin", "/bin"] if os.path.isdir(d))
    assert shutil.which("cargo", path=path) is None, f"cargo is on {path}: the test cannot hide it"
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("CARGO", "RUSTUP", "RUST", "FAULTPID"))}
    env.update(PATH=path, HOME=str(home))
    return env


def test_installed_binary_alone_builds_synthesises_and_tunes_the_same_bytes(faultpid_bin, tmp_path):
    install = tmp_path / "install"
    install.mkdir()
    binary = install / "faultpid"
    shutil.copy2(faultpid_bin, binary)
    assert [p.name for p in install.iterdir()] == ["faultpid"]
    home = tmp_path / "home"
    installed = tmp_path / "installed-run"
    in_tree = tmp_path / "in-tree-run"
    for d in (home, installed, in_tree):
        d.mkdir()
    run_all(binary, installed, bare_environment(home))
    run_all(faultpid_bin, in_tree, dict(os.environ))

    got, want = files_of(installed), files_of(in_tree)
    assert sorted(got) == sorted(want)
    assert {"fmus/faultpid_plant.fmu", "fmus/faultpid_pid.fmu", "fmus/faultpid_faults.fmu",
            "bundle/faultpid_loop.ssp", "bundle/tuning.json", "tuned_pid.fmu"} <= set(got)
    different = [name for name in got if got[name] != want[name]]
    print(f"installed run: {len(got)} files, {sum(map(len, got.values()))} bytes; "
          f"different from the in-tree run: {different}")
    assert different == []
    # The binary left nothing beside itself and wrote nothing under HOME.
    assert [p.name for p in install.iterdir()] == ["faultpid"]
    assert list(home.iterdir()) == []


def test_the_binary_carries_the_fmus_and_names_no_path_of_the_source_tree(faultpid_bin, fmu_dir):
    """Every packaged FMU's `.so` is inside the binary byte for byte, and nothing in the binary
    (nor in the FMU and describe binaries it carries) points back to the source tree it was
    built from: it cannot read from there at run time."""
    data = pathlib.Path(faultpid_bin).read_bytes()
    root = str(ROOT).encode()
    print(f"{faultpid_bin}: {len(data)} bytes, {data.count(root)} occurrences of {ROOT}")
    assert data.count(root) == 0
    for fmu in ("faultpid_plant", "faultpid_pid", "faultpid_faults"):
        with zipfile.ZipFile(fmu_dir / f"{fmu}.fmu") as z:
            so = z.read(f"binaries/linux64/{fmu}.so")
        assert data.find(so) >= 0, f"{fmu}.so of {fmu_dir} is not the one built into {faultpid_bin}"
