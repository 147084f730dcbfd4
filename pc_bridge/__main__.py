import sys

from pc_bridge.cli import main

sys.exit(main())
