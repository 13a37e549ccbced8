"""Small user-visible fixes of the restructure: closed pipes, the mlp extra, 'wrote PATH'."""

from graspsim.cli import main


def test_a_closed_pipe_ends_quietly():
    """``graspsim ... | head``: no BrokenPipeError traceback when the reader goes away."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "graspsim", "objects", "list"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the command writes anything
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err
    assert proc.returncode == 0


def test_mlp_without_torch_names_the_extra_in_one_line(tmp_path, monkeypatch, capsys):
    import builtins

    real_import = builtins.__import__

    def no_torch(name, *args, **kwargs):
        if name == "torch" or name.startswith("torch."):
            raise ModuleNotFoundError("No module named 'torch'", name="torch")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_torch)  # as if the mlp extra were absent
    code = main(["classify", "train", "--data", "recordings/synthetic/s01", "--model", "mlp",
                 "-o", str(tmp_path / "m")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and "'mlp' extra" in err[0] and "graspsim[mlp]" in err[0]


def test_trial_with_rrd_says_what_it_wrote(tmp_path, capsys):
    path = tmp_path / "t.rrd"
    assert main(["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "hook",
                 "--rrd", str(path)]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    assert path.stat().st_size > 1000
