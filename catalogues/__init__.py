"""catalogues: component data (maxon EC flat motors, GP gearheads), loading, validation, fits."""
