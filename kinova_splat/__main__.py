import sys

from kinova_splat.cli import main

sys.exit(main())
