import sys

from symrotor.cli import entry

sys.exit(entry())
