"""Linearisation, LQR gain and the LQ tracking control law of the thesis, controller node."""
