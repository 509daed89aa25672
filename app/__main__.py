"""`python -m app` runs the `codesign-tui` console script (for a checkout that is not installed)."""

from app.cli import main

if __name__ == "__main__":
    main()
