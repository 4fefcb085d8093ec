"""The acoustic channel: one authoritative model of the water between the vehicles."""
