"""Sub-commands of ``gam``; one module each, see :mod:`gam.cli`."""
