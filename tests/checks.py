"""A list of named checks for the Python tests that CTest runs (report_browser, figures)."""


class Checks:
    def __init__(self):
        self.failures = []

    def __call__(self, ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            self.failures.append(what)

    def exit_code(self, name):
        """Prints the verdict; 0 when every check passed, else 1."""
        print(f"{len(self.failures)} failed" if self.failures else f"{name}: all checks passed")
        return 1 if self.failures else 0
