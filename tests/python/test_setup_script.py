"""scripts/setup.sh, which the README's two commands run first: on a bare
machine it installs the Debian packages the build needs, and where it cannot it
stops at once with the one line to run (issue 11: the test command failed after
two minutes on a machine without libclang-dev). apt-get, dpkg, id and sudo are
replaced by stubs on PATH, so the test changes nothing on the machine."""

import os
import pathlib
import shutil
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]


def stub_bin(tmp_path, uid, has_sudo=False):
    d = tmp_path / "bin"
    d.mkdir()
    log = tmp_path / "calls.txt"
    stubs = {
        "id": f'[ "$1" = -u ] && echo {uid} || /usr/bin/id "$@"',
        "dpkg": "exit 1",  # every package missing
        "apt-get": f'echo "apt-get $*" >> {log}',
    }
    if has_sudo:
        stubs["sudo"] = f'[ "$1" = -n ] && shift; [ "$1" = true ] && exit 0; echo "sudo $*" >> {log}; "$@"'
    for name, body in stubs.items():
        f = d / name
        f.write_text("#!/bin/sh\n" + body + "\n")
        f.chmod(0o755)
    # The real cargo and python3 stay reachable; sudo only when stubbed.
    path = [str(d)]
    for tool in ("cargo", "python3", "bash", "ls"):
        p = shutil.which(tool)
        if p:
            path.append(str(pathlib.Path(p).parent))
    env = {k: v for k, v in os.environ.items() if k != "LIBCLANG_PATH"}
    env["PATH"] = os.pathsep.join(dict.fromkeys(path + ["/usr/bin", "/bin"]))
    return env, log


def run_setup(env):
    return subprocess.run(["bash", "scripts/setup.sh", "--tests"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)


def test_setup_without_root_names_the_missing_package_and_the_install_line(tmp_path):
    env, log = stub_bin(tmp_path, uid=1000)
    # no sudo anywhere on this PATH: drop the real one by shadowing it with a failing stub
    (tmp_path / "bin" / "sudo").write_text("#!/bin/sh\nexit 1\n")
    (tmp_path / "bin" / "sudo").chmod(0o755)
    r = run_setup(env)
    assert r.returncode == 1, r
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1, r.stderr
    assert "libclang-dev" in lines[0] and "apt-get install -y" in lines[0], lines
    assert not log.exists(), "apt-get must not run without root"


def test_setup_as_root_installs_libclang_with_apt_before_anything_else(tmp_path):
    env, log = stub_bin(tmp_path, uid=0)
    r = run_setup(env)
    assert r.returncode == 0, r.stderr
    calls = log.read_text().splitlines()
    assert calls[0] == "apt-get update -qq", calls
    assert calls[1].startswith("apt-get install -y -qq") and "libclang-dev" in calls[1], calls


def test_setup_with_passwordless_sudo_installs_through_sudo(tmp_path):
    env, log = stub_bin(tmp_path, uid=1000, has_sudo=True)
    r = run_setup(env)
    assert r.returncode == 0, r.stderr
    calls = log.read_text().splitlines()
    assert any(c.startswith("sudo apt-get install") and "libclang-dev" in c for c in calls), calls
