"""``aslb-coop`` subcommands (one module each: ``configure(parser)``, ``run(args)``), the demo."""
