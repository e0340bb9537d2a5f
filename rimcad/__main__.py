import sys

from rimcad.cli import main

sys.exit(main())
