from rlplay.cli import main

raise SystemExit(main())
