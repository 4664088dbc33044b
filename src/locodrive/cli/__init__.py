"""The ``locodrive`` command line: a thin shell that parses options, calls the library and prints.

Commands: ``modal`` (Tab. 3), ``model`` (summary, coordinates, ``--dump``), ``export`` (matrices).  Bad
input ends with a one-line message naming the field, the value and what was expected, and exit code 2.
"""
