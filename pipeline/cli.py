"""rollcomp command line (placeholder, filled in by the foundation work)."""
def main(argv=None):
    return 0
