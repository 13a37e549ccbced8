from graspsim.cli import main


def test_help_lists_commands(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    assert "graspsim" in out


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
