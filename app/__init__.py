"""The segcore explorer: a Panel app over the exact-solution core (``panel serve app``)."""
