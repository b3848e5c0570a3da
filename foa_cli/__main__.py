from foa_cli.cli import main

main()
