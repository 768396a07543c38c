"""What the vehicles fly in: terrain, wind, faults, scenarios, rover manoeuvres, ground effect."""
