# A rule's command with its output in the rule's log; when it fails, the log's last lines go to the terminal too
# (Snakemake itself names only the rule), and the rule keeps the command's exit status.
LOG_TAIL_LINES = 15


def logged(cmd):
    """``cmd > {log} 2>&1``, and on failure the last LOG_TAIL_LINES lines of {log} on standard error."""
    return (f"( {cmd} ) > {{log}} 2>&1 || {{{{ rc=$?; echo \"--- the last lines of {{log}} (exit status $rc):\" >&2; "
            f"tail -n {LOG_TAIL_LINES} {{log}} >&2; exit $rc; }}}}")
