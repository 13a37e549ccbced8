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


def _every_parser(parser, path=("graspsim",)):
    """(command path, parser) for the parser and every sub-command below it."""
    import argparse

    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _every_parser(sub, (*path, name))


def test_every_help_page_renders_and_explains():
    """Each command's --help formats (no stray %% escapes) and every option says what it does."""
    from graspsim.cli import build_parser

    pages = list(_every_parser(build_parser()))
    assert len(pages) > 30
    for path, parser in pages:
        text = parser.format_help()
        assert "%%" not in text and "%(" not in text, (path, "unformatted % in help")
        for action in parser._actions:
            if action.option_strings and action.dest != "help":
                assert action.help, (path, action.option_strings, "option without help")


def test_every_numeric_option_refuses_nonsense(capsys):
    """No option takes a bare int/float (which let -5, nan and inf through); a few by hand."""
    from graspsim.cli import build_parser

    for path, parser in _every_parser(build_parser()):
        for action in parser._actions:
            assert action.type not in (int, float) or action.choices, (path, action.dest)
    for argv in (["plan", "bh3", "can_66", "--budget", "0"],
                 ["experiment", "run", "x.yaml", "-o", "out", "--jobs", "-2"],
                 ["hands", "render", "bh3", "--width", "-5"],
                 ["pmd", "synth", "-o", "s", "--enslaving", "nan"]):
        try:
            main(argv)
        except SystemExit as exc:
            assert exc.code == 2, argv
        else:
            raise AssertionError(f"accepted: {argv}")
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "expected" in err, (argv, err)
