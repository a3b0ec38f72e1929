import sys

from teabot.launch import script

sys.exit(script())
