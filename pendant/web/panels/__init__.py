"""The pendant's panels: status (always visible), Jog, Teach, Program, Plots."""
