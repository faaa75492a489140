"""The command line every rule script shares: `SCRIPT SOURCE_DIR [--OPTION FILE]` or `SCRIPT --self-test DIR`."""
import os


def rule_main(argv, doc, check, self_test, option, default_file):
    """Runs check(SOURCE_DIR, FILE) or self_test(DIR); FILE is --OPTION's or default_file beside the script."""
    args = argv[1:]
    here = os.path.dirname(os.path.abspath(default_file))
    if args[:1] == ["--self-test"]:
        return self_test(args[1] if len(args) > 1 else here)
    if not args or args[0].startswith("-"):
        print(doc)
        return 2
    path = default_file
    if len(args) == 3 and args[1] == option:
        path = args[2]
    elif len(args) != 1:
        print(doc)
        return 2
    return check(args[0], path)
