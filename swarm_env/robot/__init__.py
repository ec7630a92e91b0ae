"""The e-puck model: geometry, sensors, actuators and battery (thesis 3.2)."""
