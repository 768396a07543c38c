"""The final approach, the touchdown monitor and the rest check on the pad."""
