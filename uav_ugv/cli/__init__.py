"""``uav-ugv`` subcommands (one module each: ``configure(parser)``, ``run(args)``)."""
