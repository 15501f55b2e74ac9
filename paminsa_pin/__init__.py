"""paminsa-pin: Pinocchio-based rigid-body dynamics of the PAMINSA parallel manipulator."""
