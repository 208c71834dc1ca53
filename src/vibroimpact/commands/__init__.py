"""CLI sub-commands that live in their own modules (see ``vibroimpact.cli.PLUGINS``)."""
