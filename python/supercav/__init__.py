"""supercav: dynamics and control of a supercavitating vehicle with cavity memory."""
