"""The quadcopter and the rover: parameters from the URDFs, models, pad contact."""
