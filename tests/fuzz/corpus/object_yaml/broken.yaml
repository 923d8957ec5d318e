name: box
mass_kg: [
