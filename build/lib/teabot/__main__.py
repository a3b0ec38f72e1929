import sys

from teabot.cli import main

sys.exit(main())
