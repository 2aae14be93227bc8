import sys

from symrotor.cli import main

sys.exit(main())
