"""The pymunk world: arena walls, floor zones, cylinders and e-puck bodies."""
