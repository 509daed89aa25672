This is not a robot description, just text.
