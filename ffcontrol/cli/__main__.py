import sys

from ffcontrol.cli import main

sys.exit(main())
