import sys

from sim_eval.mismatch.evaluate import main

sys.exit(main())
