"""The Panel dashboard over rotor_core (served by ``panel serve app/dashboard.py``)."""
