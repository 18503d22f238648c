"""Command-line subcommands of this subpackage. Keep imports of heavy modules inside the handlers."""


def register(sub) -> None:
    """Add this subpackage's subcommands to the top-level ``rfsg`` parser."""


def register_bench(bench_sub) -> None:
    """Add this subpackage's ``rfsg bench <name>`` benchmarks."""
