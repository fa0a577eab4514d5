import sys

from mtlstudio.cli import main

sys.exit(main())
