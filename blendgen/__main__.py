from blendgen.cli import main

raise SystemExit(main())
