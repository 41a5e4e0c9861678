"""A target of an earlier commit, built once in a git worktree under BUILD_DIR (shared by the
benchmarks that compare today's code with the code of the day an issue was filed)."""

import os
import subprocess


def in_history(root, commit):
    """Whether the clone at `root` holds `commit`."""
    return subprocess.run(["git", "-C", root, "cat-file", "-e", commit + "^{commit}"],
                          stderr=subprocess.DEVNULL).returncode == 0


def built_at(root, build, commit, target):
    """BUILD_DIR/filed-<commit>/build/bin/<target>, built from a worktree of `commit` unless present."""
    base = os.path.join(build, f"filed-{commit}")
    src, out = os.path.join(base, "src"), os.path.join(base, "build")
    exe = os.path.join(out, "bin", target)
    if os.path.exists(exe):
        return exe
    if not os.path.isdir(src):
        subprocess.run(["git", "-C", root, "worktree", "add", "--force", "--detach", src, commit], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run(["cmake", "-S", src, "-B", out, "-DCMAKE_BUILD_TYPE=Release"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", out, "--target", target, "-j", str(os.cpu_count() or 2)], check=True,
                   stdout=subprocess.DEVNULL)
    return exe
