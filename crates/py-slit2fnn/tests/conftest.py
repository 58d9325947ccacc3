"""Setup shared by the Python tests."""

import signal

# A test command started in the background by a shell without job control
# (`cmd &` in a script, as a CI runner may do) inherits SIGINT ignored, and
# Python then installs no KeyboardInterrupt handler: the Ctrl-C tests would
# see no interrupt. They get Python's own handler, as an interactive session
# has it.
signal.signal(signal.SIGINT, signal.default_int_handler)
