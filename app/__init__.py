"""app: the front ends (Textual app and typer CLI) over the codesign engine."""
