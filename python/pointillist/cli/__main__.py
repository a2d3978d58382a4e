from pointillist.cli.main import main

raise SystemExit(main())
